#pragma once
// ParaView files of a run's cross-section: every fields.h5 array (and any extra derived
// map) as point data of a vtkImageData at the bin centres, x (or r) along X, z along Z,
// one layer thick along Y. Written atomically.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/fields.hpp"

namespace sfs::render {

/// Extra per-cell scalars (nz x nx, z-major), e.g. the analysis maps.
using ExtraMaps = std::map<std::string, std::vector<double>>;

void write_cross_section_vti(const std::filesystem::path& path, const Fields& f, const ExtraMaps& extra = {});

}  // namespace sfs::render
