#pragma once
// Helpers of the engine's tests: an OpenMP thread count for a scope, and whether two Systems
// hold the same bits (every state array, the springs of the list and of a sector's seam).
#include <gtest/gtest.h>

#include <cstring>
#include <omp.h>
#include <vector>

#include "sim/system.hpp"

namespace sfs::test {

/// The OpenMP thread count for a scope.
class Threads {
public:
  explicit Threads(int n) : before_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(before_); }
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;

private:
  int before_;
};

template <class Column>
bool same_bits(const Column& a, const Column& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(*a.data())) == 0;
}

/// Every grain's state (and a wall grain's reference position), the list's springs and the
/// seam pairs with theirs, bit for bit.
inline ::testing::AssertionResult identical(const sim::System& a, const sim::System& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  if (p.id != q.id) return ::testing::AssertionFailure() << "grain order differs";
  using P = sim::Particles;
  constexpr sim::GrainColumn P::*arrays[] = {&P::x,  &P::y,  &P::z,  &P::vx, &P::vy, &P::vz, &P::wx, &P::wy, &P::wz,
                                              &P::fx, &P::fy, &P::fz, &P::tx, &P::ty, &P::tz, &P::x0, &P::y0, &P::z0};
  for (std::size_t k = 0; k < std::size(arrays); ++k)
    if (!same_bits(p.*arrays[k], q.*arrays[k])) return ::testing::AssertionFailure() << "array " << k << " differs";
  if (!same_bits(a.neighbors().current_history(), b.neighbors().current_history()))
    return ::testing::AssertionFailure() << "tangential history differs";
  const auto& sa = a.neighbors().seam;
  const auto& sb = b.neighbors().seam;
  if (sa.owner != sb.owner || sa.partner != sb.partner || sa.image != sb.image || !same_bits(sa.history, sb.history))
    return ::testing::AssertionFailure() << "seam pairs differ";
  return ::testing::AssertionSuccess();
}

}  // namespace sfs::test
