#pragma once
// A small synthetic fields set with distinct values in every cell and component.
#include "core/fields.hpp"

namespace sfs::test {

inline Fields synthetic_fields(std::size_t nx = 7, std::size_t nz = 5) {
  Fields f;
  f.grid.geometry = GeometryType::linear;
  for (std::size_t i = 0; i < nx; ++i) f.grid.x.push_back(-3.15 + 0.9 * static_cast<double>(i));
  for (std::size_t k = 0; k < nz; ++k) f.grid.z.push_back(0.45 + 0.9 * static_cast<double>(k));
  f.grid.spacing = 0.9;
  f.grid.extent_y = 6.0;
  f.t_start = 2.0;
  f.t_end = 5.0;
  f.samples = 15;
  f.kernel = KernelType::heaviside;
  f.kernel_width = 0.9;
  f.preset = Preset{}.to_json();
  f.provenance = {{"tool", "sfsreport-test"}};
  for (const auto& spec : field_specs()) {
    if (!spec.required) continue;
    auto& a = f.add(spec.name);
    for (std::size_t n = 0; n < a.values().size(); ++n)
      a.values()[n] = static_cast<double>(n) * 0.5 + static_cast<double>(spec.ncomp) * 1e-3;
  }
  return f;
}

}  // namespace sfs::test
