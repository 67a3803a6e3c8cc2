#pragma once
// Which grains each thread handles in a step. The force loop's cost per grain is uneven
// (the free surface, the walls), so its owner ranges split the expected work recorded at
// each filter (NeighborList::Active::work) rather than the grains, and then follow the
// speed each thread shows (RangeBalance): the cores of a shared machine do not run at the
// same speed, nor at a constant one. Results do not depend on the ranges (force_loop.hpp).
// Every other per-grain loop of a step (kicks, drift, wall motion, displacement checks)
// uses the force loop's ranges, so a grain's data stays in one core's cache from one force
// evaluation to the next; with an even split instead, the grains between the two borders
// crossed cores twice a step.
#include <algorithm>
#include <cstdint>
#include <omp.h>
#include <vector>

namespace sfs::sim {

/// The unit of the thread ranges: a range is whole units ("batches" of owners below), small
/// so that the ranges can follow the threads' speeds finely. The force loop runs a range in
/// larger blocks (owners_per_block, force_loop.hpp).
inline constexpr std::int64_t owners_per_batch = 64;

struct GrainRange {
  std::int64_t begin = 0, end = 0;
};

/// The split of n grains into thread ranges, from the cumulative work before each grain
/// (n + 1 entries; null or of another length: split the batches evenly).
struct GrainSplit {
  const std::uint32_t* work = nullptr;
  std::int64_t n = 0;
  /// Explicit first batches of bound_parts parts (bound_parts + 1 entries), used instead of
  /// the work split when the part count matches.
  const std::int64_t* bounds = nullptr;
  int bound_parts = 0;

  [[nodiscard]] std::int64_t batches() const { return (n + owners_per_batch - 1) / owners_per_batch; }

  /// The first batch whose work before it is at least target (work must be set).
  [[nodiscard]] std::int64_t batch_at_work(std::uint64_t target) const {
    std::int64_t lo = 0, hi = batches();
    while (lo < hi) {
      const std::int64_t mid = (lo + hi) / 2;
      if (work[mid * owners_per_batch] < target) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  /// First batch of part t of nparts (t = nparts: the end).
  [[nodiscard]] std::int64_t first_batch(int t, int nparts) const {
    const std::int64_t nb = batches();
    if (t <= 0) return 0;
    if (t >= nparts) return nb;
    if (bounds != nullptr && nparts == bound_parts) return bounds[t];
    if (work == nullptr) return nb * t / nparts;
    return batch_at_work(static_cast<std::uint64_t>(work[n]) * static_cast<std::uint64_t>(t) /
                         static_cast<std::uint64_t>(nparts));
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

/// Thread ranges that follow the threads' measured speeds. Each evaluation reports how long
/// each thread worked on its range; a thread's speed (work per second, smoothed over
/// steps) sets its share of the next split, and a border moves by at most one batch a
/// step, so that a grain changes cores rarely. Starts from the work split; restarts when
/// the grain or thread count changes. Only the speed depends on it, never a result.
class RangeBalance {
public:
  /// The split for this evaluation (the work prefix as grain_split takes it).
  GrainSplit split(const std::vector<std::uint32_t>& work, std::int64_t n, int nparts);
  /// Busy seconds of each part during the evaluation that used the last split.
  void report(const std::vector<double>& busy);
  /// Whether the ranges adapt (else they stay the work split): on by default.
  bool adapt = true;

private:
  GrainSplit base_;
  std::vector<std::int64_t> bounds_;
  std::vector<double> speed_;
  std::int64_t n_ = -1;
  int parts_ = 0;
};

inline GrainSplit RangeBalance::split(const std::vector<std::uint32_t>& work, std::int64_t n, int nparts) {
  base_ = grain_split(work, n);
  if (!adapt || nparts < 2 || base_.work == nullptr || base_.batches() < nparts) return base_;
  if (n != n_ || nparts != parts_) {
    n_ = n, parts_ = nparts;
    bounds_.resize(static_cast<std::size_t>(nparts) + 1);
    for (int t = 0; t <= nparts; ++t) bounds_[static_cast<std::size_t>(t)] = base_.first_batch(t, nparts);
    speed_.assign(static_cast<std::size_t>(nparts), 0.0);
  }
  GrainSplit s = base_;
  s.bounds = bounds_.data();
  s.bound_parts = nparts;
  return s;
}

inline void RangeBalance::report(const std::vector<double>& busy) {
  if (!adapt || parts_ < 2 || base_.work == nullptr || busy.size() != static_cast<std::size_t>(parts_)) return;
  const std::uint32_t* work = base_.work;
  const auto at = [&](std::int64_t batch) { return work[std::min(base_.n, batch * owners_per_batch)]; };
  // Speeds, smoothed over about 20 steps (one step's time is noisy: interrupts, the
  // other guests of a shared machine).
  constexpr double smoothing = 0.05;
  const auto work_of = [&](int t) {
    return static_cast<double>(at(bounds_[static_cast<std::size_t>(t) + 1]) - at(bounds_[static_cast<std::size_t>(t)]));
  };
  // An evaluation with a part that did no measurable work says nothing: all or none.
  for (int t = 0; t < parts_; ++t)
    if (!(busy[static_cast<std::size_t>(t)] > 0.0) || !(work_of(t) > 0.0)) return;
  double total = 0.0;
  for (int t = 0; t < parts_; ++t) {
    const double speed = work_of(t) / busy[static_cast<std::size_t>(t)];
    double& v = speed_[static_cast<std::size_t>(t)];
    v = v > 0.0 ? (1.0 - smoothing) * v + smoothing * speed : speed;
    total += v;
  }
  // Each part's share of the work in proportion to its speed, the borders moving by at
  // most one batch and keeping every part at least one batch.
  double before = 0.0;
  for (int t = 1; t < parts_; ++t) {
    before += speed_[static_cast<std::size_t>(t - 1)];
    const auto target = base_.batch_at_work(static_cast<std::uint64_t>(static_cast<double>(work[base_.n]) * before / total));
    std::int64_t& b = bounds_[static_cast<std::size_t>(t)];
    b = std::clamp(target, b - 1, b + 1);
    b = std::clamp(b, bounds_[static_cast<std::size_t>(t - 1)] + 1, base_.batches() - (parts_ - t));
  }
}

}  // namespace sfs::sim
