#pragma once
// fields.h5: the time-averaged cross-section fields written by the sampler (or by
// `lammps import`) and read by analysis and render (docs/design.md §7, §12).
//
// Layout (schema version 2):
//   /                 attrs: format="sfsreport-fields", schema_version, geometry,
//                            t_start, t_end, samples, kernel, kernel_width,
//                            preset (JSON text), provenance (JSON text)
//   /grid/x           cell centres across the split, x (linear) or r (cylindrical) [d]
//   /grid/z           cell centres along z [d]; attrs spacing, extent_y (symmetry depth)
//   /fields/<name>    [nz][nx] or [nz][nx][ncomp] doubles, attrs units, description
//   /blocks           attr count = K; /blocks/t_start, /blocks/t_end [K] (first and last
//                     sample of each block, driven time [t0]), /blocks/samples [K]
//   /blocks/fields/<name>  [K][nz][nx] or [K][nz][nx][ncomp]: each time block's own
//                     averages of every /fields array (the analysis's error bars)
//   /snapshot/{x,y,z,radius,vx,vy,vz}  optional: free grains at the last sample
// Version 1 files (no /blocks) are still read: they have no blocks, and the analysis
// then falls back to errors from the scatter of cells, which the report flags.
// Tensors use the component order of units.hpp (xx, yy, zz, xy, xz, yz), in the
// (x, y, z) basis for the linear cell and the local (r, phi, z) basis for the
// cylindrical one; stress is compression positive.
#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/preset.hpp"

namespace sfs {

inline constexpr int fields_schema_version = 2;
/// The oldest schema this version reads (version 1: no time blocks).
inline constexpr int fields_oldest_schema_version = 1;

/// A field on the cross-section grid: nz x nx cells with ncomp components each,
/// stored z-major ([iz][ix][c]) as in the file.
class CellArray {
public:
  CellArray() = default;
  CellArray(std::size_t nz, std::size_t nx, std::size_t ncomp, double fill = 0.0)
      : nz_(nz), nx_(nx), nc_(ncomp), v_(nz * nx * ncomp, fill) {}

  [[nodiscard]] std::size_t nz() const { return nz_; }
  [[nodiscard]] std::size_t nx() const { return nx_; }
  [[nodiscard]] std::size_t ncomp() const { return nc_; }
  [[nodiscard]] double& operator()(std::size_t iz, std::size_t ix, std::size_t c = 0) {
    return v_[(iz * nx_ + ix) * nc_ + c];
  }
  [[nodiscard]] double operator()(std::size_t iz, std::size_t ix, std::size_t c = 0) const {
    return v_[(iz * nx_ + ix) * nc_ + c];
  }
  [[nodiscard]] std::vector<double>& values() { return v_; }
  [[nodiscard]] const std::vector<double>& values() const { return v_; }

private:
  std::size_t nz_ = 0, nx_ = 0, nc_ = 0;
  std::vector<double> v_;
};

struct CrossSectionGrid {
  GeometryType geometry = GeometryType::linear;
  std::vector<double> x;  ///< cell centres across the split: x or r [d]
  std::vector<double> z;  ///< cell centres along z [d]
  double spacing = 0.9;   ///< cell size [d]
  double extent_y = 0.0;  ///< depth averaged over: length_y [d] (linear) or the sector, 2 pi for the full cell [rad]
  [[nodiscard]] std::size_t nx() const { return x.size(); }
  [[nodiscard]] std::size_t nz() const { return z.size(); }
};

/// What each named field is: the schema's table, shared by writer, reader and docs.
struct FieldSpec {
  std::string_view name;
  std::size_t ncomp;
  std::string_view units;
  bool required;
  std::string_view description;
};
[[nodiscard]] const std::vector<FieldSpec>& field_specs();
[[nodiscard]] const FieldSpec& field_spec(std::string_view name);

/// Free grains at the last sample (optional /snapshot group): what the 3-D figure and the
/// .vtp file show. Positions [d], radii [d], velocities [d/t0], in the lab frame.
struct Snapshot {
  std::vector<double> x, y, z, radius, vx, vy, vz;
  [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// One time block of the averaging window: its own averages of every field.
struct FieldBlock {
  double t_start = 0.0, t_end = 0.0;  ///< driven times of its first and last sample [t0]
  std::int64_t samples = 0;
  std::map<std::string, CellArray, std::less<>> arrays;  ///< the same names as Fields::arrays
  [[nodiscard]] const CellArray& at(std::string_view name) const;
};

struct Fields {
  CrossSectionGrid grid;
  double t_start = 0.0;        ///< averaging window [t0, driven time]
  double t_end = 0.0;
  std::int64_t samples = 0;    ///< number of time samples averaged
  KernelType kernel = KernelType::heaviside;
  double kernel_width = 0.0;
  nlohmann::json preset;       ///< the effective preset
  nlohmann::json provenance;   ///< how it was made
  std::map<std::string, CellArray, std::less<>> arrays;
  Snapshot snapshot;           ///< may be empty
  std::vector<FieldBlock> blocks;  ///< time blocks, in time order (empty: a version-1 file)
  int schema_version = fields_schema_version;  ///< of the file it was read from

  /// A new zeroed array of the schema's shape for this name.
  CellArray& add(std::string_view name);
  [[nodiscard]] const CellArray& at(std::string_view name) const;
  [[nodiscard]] CellArray& at(std::string_view name);
  [[nodiscard]] bool has(std::string_view name) const { return arrays.find(name) != arrays.end(); }
};

/// Writes atomically (temporary name, then rename). Throws RuntimeError.
void write_fields(const std::filesystem::path& path, const Fields& fields);
/// Reads and validates: a missing, non-HDF5, truncated or wrong-version file, a
/// missing required dataset or a shape mismatch gives a RuntimeError naming the file.
[[nodiscard]] Fields read_fields(const std::filesystem::path& path);
/// The effective preset a fields file records, read alone (no dataset): what a command checks
/// the folder's preset.json against. Throws RuntimeError as read_fields does.
[[nodiscard]] nlohmann::json read_fields_preset(const std::filesystem::path& path);

}  // namespace sfs
