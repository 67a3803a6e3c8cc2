#pragma once
// The drive's first frame against the packing it started from. The deck writes every atom's
// position at driven step 0 (write_dump, dumps/<hash>/start.dump): for a deck that reads a
// settled packing that is its data file's, for one that settles the poured cell the
// settled.data its settling wrote. Import checks the one against the other, so that the run
// the dumps hold is tied to the packing beside them by what LAMMPS itself wrote, not only by
// where the dumps lie: another deck's dumps put into this deck's folder under its name (the
// thirteenth review's F2: a deck from the engine's packing given the dumps of LAMMPS's own
// settling) start elsewhere.
#include <cstdint>
#include <filesystem>

namespace sfs::lammps {

/// The largest distance a position may differ by between the two (both are written to 17
/// digits, so they agree to round-off; a periodic axis's image is taken).
inline constexpr double start_frame_tolerance = 1e-9;

/// The box of the run, lo and hi per axis: LAMMPS keeps it for the whole run.
struct RunBox {
  double bounds[3][2] = {};
};

/// Checks the start frame (one frame at step 0, columns id x y z, `atoms` rows) against the
/// box and the Atoms section of `packing` (a LAMMPS data file): the box to the digit, with the
/// deck's boundaries (`periodic` per axis), and every position (a periodic axis's image
/// taken). Throws RuntimeError naming the files, the line, the atom and both values; returns
/// the box, which every frame of the drive's dumps must repeat.
RunBox check_start_frame(const std::filesystem::path& start_dump, const std::filesystem::path& packing, std::int64_t atoms,
                         const bool periodic[3]);

}  // namespace sfs::lammps
