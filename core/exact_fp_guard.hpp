#pragma once
// The engine's and the coarse-graining's headers hold inline floating-point code that must
// be compiled alike everywhere (no FMA contraction; cmake/ExactFloatingPoint.cmake): a
// target that includes them without linking sfs::exact_fp stops here instead of linking
// two different definitions of the same inline function.
#ifndef SFS_EXACT_FP
#error "this target includes engine or coarse-graining headers: link sfs::exact_fp (cmake/ExactFloatingPoint.cmake)"
#endif
