#pragma once
// Columns that start on a cache line. std::vector's storage is only 16-byte aligned: a column
// that starts 16, 32 or 48 bytes into a line has every 64-byte vector load split across two
// lines, and which columns do depends on what the allocator happened to hand out (two copies of
// one run in one process differed by about 2 % in speed). The grains' columns (sim/particles.hpp)
// in these ran the `linear` drive 2.7 % faster on one thread and 3.0 % on two, in paired runs
// with the same bits (bench/README.md); the force loop's batch columns are held in them too.
#include <cstddef>
#include <new>
#include <vector>

namespace sfs::sim {

inline constexpr std::size_t cache_line_bytes = 64;

/// std::allocator, but every allocation starts on a cache line.
template <class T>
struct CacheAlignedAllocator {
  using value_type = T;
  CacheAlignedAllocator() = default;
  template <class U>
  constexpr CacheAlignedAllocator(const CacheAlignedAllocator<U>&) noexcept {}
  [[nodiscard]] T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{cache_line_bytes}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{cache_line_bytes}); }
  template <class U>
  bool operator==(const CacheAlignedAllocator<U>&) const noexcept { return true; }
};

template <class T>
using CacheAlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

}  // namespace sfs::sim
