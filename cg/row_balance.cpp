#include "cg/row_balance.hpp"

#include <algorithm>

namespace sfs::cg {

std::vector<std::size_t> RowBalance::borders(std::size_t threads) const {
  const std::size_t rows = grains_.size();
  std::vector<std::size_t> b(threads + 1, 0);
  b[threads] = rows;
  std::vector<double> before(rows + 1, 0.0);  // the work below each row border
  for (std::size_t r = 0; r < rows; ++r) before[r + 1] = before[r] + grain_cost_ * grains_[r] + contact_cost_ * contacts_[r];
  const double total = before[rows];
  const bool even = !tallied_ || !(total > 0.0) || threads > rows;
  for (std::size_t t = 1; t < threads; ++t) {
    if (even) {
      b[t] = rows * t / threads;
      continue;
    }
    // Of the two borders around the thread's share of the work, the nearer one.
    const double target = total * static_cast<double>(t) / static_cast<double>(threads);
    auto k = static_cast<std::size_t>(std::lower_bound(before.begin(), before.end(), target) - before.begin());
    if (k > 0 && target - before[k - 1] < before[k] - target) --k;
    // Every thread at least one row: an empty range in the middle would still meet the items
    // that span it.
    b[t] = std::clamp(k, b[t - 1] + 1, rows - (threads - t));
  }
  return b;
}

void RowBalance::update(const std::vector<Tally>& tallies) {
  double g = 0, c = 0, gs = 0, cs = 0;
  for (const auto& t : tallies) {
    for (std::size_t k = 0; k < t.grains.size(); ++k) {
      grains_[t.first_row + k] = t.grains[k], contacts_[t.first_row + k] = t.contacts[k];
      g += t.grains[k], c += t.contacts[k];
    }
    gs += t.grain_seconds, cs += t.contact_seconds;
  }
  if (g > 0 && gs > 0) grain_cost_ = gs / g;
  if (c > 0 && cs > 0) contact_cost_ = cs / c;
  tallied_ = true;
}

}  // namespace sfs::cg
