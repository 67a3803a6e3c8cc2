#include "lammps/touching_pairs.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace sfs::lammps {

namespace {

/// One axis of the cell list: open (bins over the atoms' extent) or periodic (bins over the
/// period, coordinates wrapped into it).
struct Axis {
  bool periodic = false;
  double lo = 0, width = 1, period = 0;
  long bins = 1;
  Axis(const std::vector<double>& v, bool periodic_axis, double period_length, double cell) : periodic(periodic_axis) {
    if (periodic) {
      period = period_length;
      bins = std::max(1L, static_cast<long>(std::floor(period / cell)));
      width = period / static_cast<double>(bins);
      return;
    }
    const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
    lo = *mn;
    bins = std::max(1L, static_cast<long>(std::floor((*mx - lo) / cell)) + 1);
    bins = std::min(bins, 4096L);  // a frame spread absurdly wide still gets a bounded grid
    width = std::max(cell, (*mx - lo) / static_cast<double>(bins) * (1 + 1e-12));
  }
  [[nodiscard]] long bin(double v) const {
    if (periodic) {
      const double w = v - period * std::floor(v / period);
      return std::clamp(static_cast<long>(w / width), 0L, bins - 1);
    }
    return std::clamp(static_cast<long>((v - lo) / width), 0L, bins - 1);
  }
  /// The bins next to b (itself included), each once.
  [[nodiscard]] std::vector<long> around(long b) const {
    std::vector<long> out;
    for (long d = -1; d <= 1; ++d) {
      long c = b + d;
      if (periodic) c = ((c % bins) + bins) % bins;
      else if (c < 0 || c >= bins) continue;
      if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
    }
    return out;
  }
};

}  // namespace

std::vector<TouchingPair> touching_pairs(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                                         const std::vector<double>& r, const std::vector<char>& wall, const sim::Domain& dom,
                                         double round_off) {
  std::vector<TouchingPair> out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  const double cell = 2.0 * *std::max_element(r.begin(), r.end());
  const Axis ax(x, dom.periodic_x, dom.lx, cell), ay(y, dom.periodic_y, dom.ly, cell), az(z, false, 0.0, cell);
  const auto key = [&](long i, long j, long k) { return static_cast<std::size_t>((i * ay.bins + j) * az.bins + k); };
  // Counting sort of the atoms by bin.
  const auto cells = static_cast<std::size_t>(ax.bins * ay.bins * az.bins);
  std::vector<std::size_t> start(cells + 1, 0), order(n), bin_of(n);
  for (std::size_t a = 0; a < n; ++a) bin_of[a] = key(ax.bin(x[a]), ay.bin(y[a]), az.bin(z[a])), ++start[bin_of[a] + 1];
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t a = 0; a < n; ++a) order[fill[bin_of[a]]++] = a;
  const auto mx = dom.image_x(), my = dom.image_y();
  for (std::size_t a = 0; a < n; ++a) {
    const long bi = ax.bin(x[a]), bj = ay.bin(y[a]), bk = az.bin(z[a]);
    for (const long i : ax.around(bi))
      for (const long j : ay.around(bj))
        for (const long k : az.around(bk)) {
          const std::size_t c = key(i, j, k);
          for (std::size_t s = start[c]; s < start[c + 1]; ++s) {
            const std::size_t b = order[s];
            if (b <= a || (wall[a] && wall[b])) continue;
            const double dx = mx(x[a] - x[b]), dy = my(y[a] - y[b]), dz = z[a] - z[b];
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz), sum = r[a] + r[b];
            if (d < sum * (1.0 - round_off)) out.push_back({a, b, sum - d});
          }
        }
  }
  return out;
}

}  // namespace sfs::lammps
