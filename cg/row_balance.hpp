#pragma once
// How CoarseGrainer::add_sample shares the grid's rows of bins among its threads. Rows are
// split by the work they held at the last sample: each row's grains and contacts, each
// weighted by what one grain and one contact took then (measured), so that the dense
// bottom rows, with the wall contacts, do not leave the upper rows' thread waiting. An even
// split left one thread with 1.8x the other's work on `quick`. The split changes no sum:
// every bin adds its terms in item order whichever thread owns its row.
#include <cstddef>
#include <vector>

namespace sfs::cg {

class RowBalance {
public:
  explicit RowBalance(std::size_t rows) : grains_(rows, 0.0), contacts_(rows, 0.0) {}

  /// Borders of `threads` contiguous row ranges: thread t owns rows [b[t], b[t + 1]), at
  /// least one row each (when threads <= rows). Even until a sample has been tallied.
  [[nodiscard]] std::vector<std::size_t> borders(std::size_t threads) const;

  /// One thread's tally of a sample over the rows [first_row, end_row) it owns: the grains
  /// and contacts it handled, each counted at the first of its rows the item reaches, and
  /// the seconds each loop took. Counted by the thread into its own vectors (not into the
  /// shared per-row arrays, whose border lines both threads would write), then stored.
  struct Tally {
    std::size_t first_row = 0;
    std::vector<double> grains, contacts;  ///< per row of the thread's range
    double grain_seconds = 0, contact_seconds = 0;
    void start(std::size_t first, std::size_t end) {
      first_row = first;
      grains.assign(end - first, 0.0);
      contacts.assign(end - first, 0.0);
    }
    void count_grain(std::size_t row) { grains[row - first_row] += 1.0; }
    void count_contact(std::size_t row) { contacts[row - first_row] += 1.0; }
  };
  /// After the sample, from all threads' tallies: each row's counts, and the cost of a grain
  /// and of a contact.
  void update(const std::vector<Tally>& tallies);

private:
  std::vector<double> grains_, contacts_;  ///< per row, at the last sample
  double grain_cost_ = 1.0, contact_cost_ = 1.0;
  bool tallied_ = false;
};

}  // namespace sfs::cg
