#pragma once
// Where a preset departs from the paper's simulations (core/paper.hpp): softer
// contacts, faster driving, a smaller cell, a shorter run. The report lists these at the
// top, since each changes what the results can be compared with.
#include <string>
#include <vector>

#include "core/preset.hpp"

namespace sfs::report {

struct Departure {
  std::string key;     ///< preset key path ("material.kn")
  std::string ours;    ///< our value, as text
  std::string paper;   ///< the paper's value or range, as text
  std::string effect;  ///< what the departure means for the comparison
};

/// Every departure of p from the paper's setup for its geometry; empty for a preset
/// that runs the paper's simulation.
[[nodiscard]] std::vector<Departure> departures_from_paper(const Preset& p);

}  // namespace sfs::report
