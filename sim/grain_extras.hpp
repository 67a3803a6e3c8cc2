#pragma once
// Forces a step adds to a few grains besides their pairs' (flat walls, a sector's seam pairs;
// docs/design.md §6): evaluated before the force loop, from the state it sees, and added to
// each grain just before its completion (the integrator's kick) runs in the force loop's region,
// so that a step with flat walls or a seam stays one parallel region. A grain's extras are added
// in the order they were evaluated, after its pair forces and gravity: the sums and their order
// are those of a serial pass after the loop, the same bits on any thread count.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/particles.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

class GrainExtras {
public:
  void clear() { e_.clear(); }
  /// Grain i's force gains f, its torque loses lever (the R n x F_t of a contact, as the force
  /// loop's owners and partners subtract it).
  void add(std::uint32_t i, const double f[3], const double lever[3]) {
    e_.push_back({i, {f[0], f[1], f[2]}, {lever[0], lever[1], lever[2]}});
  }
  /// Appends o's extras after this one's, in their order.
  void append(const GrainExtras& o) { e_.insert(e_.end(), o.e_.begin(), o.e_.end()); }
  /// Once every extra of the step is in: each grain's in the order they came.
  void finish() {
    std::stable_sort(e_.begin(), e_.end(), [](const Extra& a, const Extra& b) { return a.grain < b.grain; });
  }
  /// Adds the extras of the grains in r to their forces and torques (after finish()).
  void apply(Particles& p, GrainRange r) const {
    auto it = std::lower_bound(e_.begin(), e_.end(), r.begin, [](const Extra& e, std::int64_t i) { return e.grain < i; });
    for (; it != e_.end() && it->grain < r.end; ++it) {
      const std::uint32_t i = it->grain;
      p.fx[i] += it->f[0], p.fy[i] += it->f[1], p.fz[i] += it->f[2];
      p.tx[i] -= it->lever[0], p.ty[i] -= it->lever[1], p.tz[i] -= it->lever[2];
    }
  }
  [[nodiscard]] bool empty() const { return e_.empty(); }

private:
  struct Extra {
    std::uint32_t grain;
    double f[3], lever[3];
  };
  std::vector<Extra> e_;
};

}  // namespace sfs::sim
