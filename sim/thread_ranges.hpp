#pragma once
// Which grains each thread handles in a step. The force loop's cost per grain is uneven
// (the free surface, the walls), so its owner ranges split the expected work recorded at
// each filter (NeighborList::Active::work) rather than the grains. Every other per-grain
// loop of a step (kicks, drift, wall motion, displacement checks) uses the same ranges,
// so a grain's data stays in one core's cache from one force evaluation to the next;
// with an even split instead, the grains between the two borders cross cores twice a step.
#include <cstdint>
#include <omp.h>

namespace sfs::sim {

/// Owners per force-loop batch: enough touching pairs (~2 per owner) to fill vector
/// lanes, few enough that the batch stays in L1. Ranges are whole batches.
inline constexpr std::int64_t owners_per_batch = 64;

struct GrainRange {
  std::int64_t begin = 0, end = 0;
};

/// The split of n grains into thread ranges, from the cumulative work before each grain
/// (n + 1 entries; null or of another length: split the batches evenly).
struct GrainSplit {
  const std::uint32_t* work = nullptr;
  std::int64_t n = 0;

  [[nodiscard]] std::int64_t batches() const { return (n + owners_per_batch - 1) / owners_per_batch; }

  /// First batch of part t of nparts (t = nparts: the end).
  [[nodiscard]] std::int64_t first_batch(int t, int nparts) const {
    const std::int64_t nb = batches();
    if (t <= 0) return 0;
    if (t >= nparts) return nb;
    if (work == nullptr) return nb * t / nparts;
    const auto target = static_cast<std::uint64_t>(work[n]) * static_cast<std::uint64_t>(t) /
                        static_cast<std::uint64_t>(nparts);
    std::int64_t lo = 0, hi = nb;  // first batch whose work before it is >= target
    while (lo < hi) {
      const std::int64_t mid = (lo + hi) / 2;
      if (work[mid * owners_per_batch] < target) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  /// Grains of part t of nparts.
  [[nodiscard]] GrainRange part(int t, int nparts) const {
    const auto clip = [&](std::int64_t b) { return b * owners_per_batch < n ? b * owners_per_batch : n; };
    return {clip(first_batch(t, nparts)), clip(first_batch(t + 1, nparts))};
  }

  /// The calling thread's grains inside a parallel region.
  [[nodiscard]] GrainRange mine() const { return part(omp_get_thread_num(), omp_get_num_threads()); }
};

/// The split for n grains by a work prefix of n + 1 entries (anything else: even).
template <class Vec>
GrainSplit grain_split(const Vec& work, std::int64_t n) {
  return {static_cast<std::int64_t>(work.size()) == n + 1 && n > 0 ? work.data() : nullptr, n};
}

}  // namespace sfs::sim
