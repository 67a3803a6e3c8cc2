#include "core/fields.hpp"

#include <H5Cpp.h>
#include <algorithm>

#include "core/atomic_file.hpp"
#include "core/h5_util.hpp"
#include "core/json_text.hpp"
#include "core/errors.hpp"
#include "core/units.hpp"

namespace sfs {

const std::vector<FieldSpec>& field_specs() {
  using namespace units;
  static const std::vector<FieldSpec> specs = {
      {"grain_samples", 1, dimensionless, true, "grain-samples whose centre fell in the cell (kernel weight)"},
      {"contacts", 1, dimensionless, false, "contact-samples whose branch vector crossed the cell"},
      {"packing_fraction", 1, dimensionless, true, "time-averaged solid volume fraction"},
      {"velocity", 3, velocity, true, "mass-weighted mean velocity (x,y,z) or (r,phi,z)"},
      {"omega", 1, angular_velocity, false, "angular velocity V_phi/r (cylindrical cell)"},
      {"stress_contact", 6, stress, true, "contact stress, compression positive"},
      {"stress_kinetic", 6, stress, true, "kinetic stress, mean flow removed"},
  };
  return specs;
}

const FieldSpec& field_spec(std::string_view name) {
  for (const auto& s : field_specs())
    if (s.name == name) return s;
  throw RuntimeError("fields.h5 schema has no field named '" + std::string(name) + "'");
}

const CellArray& FieldBlock::at(std::string_view name) const {
  auto it = arrays.find(name);
  if (it == arrays.end()) throw RuntimeError("time block has no array '" + std::string(name) + "'");
  return it->second;
}

CellArray& Fields::add(std::string_view name) {
  const auto& spec = field_spec(name);
  auto [it, inserted] =
      arrays.insert_or_assign(std::string(name), CellArray(grid.nz(), grid.nx(), spec.ncomp));
  return it->second;
}

const CellArray& Fields::at(std::string_view name) const {
  auto it = arrays.find(name);
  if (it == arrays.end()) throw RuntimeError("fields have no array '" + std::string(name) + "'");
  return it->second;
}

CellArray& Fields::at(std::string_view name) {
  auto it = arrays.find(name);
  if (it == arrays.end()) throw RuntimeError("fields have no array '" + std::string(name) + "'");
  return it->second;
}

namespace {

constexpr const char* format_name = "sfsreport-fields";

using h5::get_double;
using h5::get_int;
using h5::get_string;
using h5::put_double;
using h5::put_int;
using h5::put_string;

void write_vector(H5::Group& g, const std::string& name, const std::vector<double>& v,
                  std::string_view units) {
  h5::write_array(g, name, v, {v.size()}, units);
}

std::vector<double> read_vector(const H5::Group& g, const std::string& name) {
  auto ds = g.openDataSet(name);
  if (ds.getSpace().getSimpleExtentNdims() != 1) throw RuntimeError("/grid/" + name + " is not 1-D");
  return h5::read_array(g, name);
}

/// The file as read back equals what was meant to be written, value for value.
void verify(const Fields& want, const std::filesystem::path& written) {
  const Fields got = read_fields(written);
  bool same = got.grid.x == want.grid.x && got.grid.z == want.grid.z && got.arrays.size() == want.arrays.size() &&
              got.blocks.size() == want.blocks.size() && got.snapshot.x == want.snapshot.x &&
              got.snapshot.vx == want.snapshot.vx && got.snapshot.vy == want.snapshot.vy && got.snapshot.vz == want.snapshot.vz;
  for (const auto& [name, a] : want.arrays) same = same && got.has(name) && got.at(name).values() == a.values();
  for (std::size_t b = 0; same && b < want.blocks.size(); ++b)
    for (const auto& [name, a] : want.blocks[b].arrays) same = same && got.blocks[b].at(name).values() == a.values();
  if (!same) throw RuntimeError("the file read back differs from what was written (disk full, or a failing disk?)");
}

}  // namespace

void write_fields(const std::filesystem::path& path, const Fields& f) {
  H5::Exception::dontPrint();
  AtomicFile out(path);
  try {
    H5::H5File file = h5::memory_file(out.temp_path().string());
    put_string(file, "format", format_name);
    put_int(file, "schema_version", fields_schema_version);
    put_string(file, "geometry", to_string(f.grid.geometry));
    put_double(file, "t_start", f.t_start);
    put_double(file, "t_end", f.t_end);
    put_int(file, "samples", f.samples);
    put_string(file, "kernel", to_string(f.kernel));
    put_double(file, "kernel_width", f.kernel_width);
    put_string(file, "preset", f.preset.dump());
    put_string(file, "provenance", f.provenance.dump());
    put_string(file, "tensor_order", "xx,yy,zz,xy,xz,yz");
    put_string(file, "stress_sign", "compression positive");

    auto grid = file.createGroup("grid");
    write_vector(grid, "x", f.grid.x, units::length);
    write_vector(grid, "z", f.grid.z, units::length);
    put_double(grid, "spacing", f.grid.spacing);
    put_double(grid, "extent_y", f.grid.extent_y);
    put_string(grid, "x_axis", f.grid.geometry == GeometryType::linear ? "x" : "r");

    auto fields = file.createGroup("fields");
    for (const auto& [name, a] : f.arrays) {
      const auto& spec = field_spec(name);
      if (a.nz() != f.grid.nz() || a.nx() != f.grid.nx() || a.ncomp() != spec.ncomp)
        throw RuntimeError("field '" + name + "' has shape [" + std::to_string(a.nz()) + "][" +
                           std::to_string(a.nx()) + "][" + std::to_string(a.ncomp()) +
                           "], the grid needs [" + std::to_string(f.grid.nz()) + "][" +
                           std::to_string(f.grid.nx()) + "][" + std::to_string(spec.ncomp) + "]");
      std::vector<hsize_t> dims = {a.nz(), a.nx()};
      if (spec.ncomp > 1) dims.push_back(a.ncomp());
      h5::write_array(fields, name, a.values(), dims, spec.units);
      auto ds = fields.openDataSet(name);
      put_string(ds, "description", std::string(spec.description));
      ds.close();
    }
    if (!f.blocks.empty()) {
      auto blocks = file.createGroup("blocks");
      const std::size_t K = f.blocks.size();
      put_int(blocks, "count", static_cast<std::int64_t>(K));
      std::vector<double> ts, te, ns;
      for (const auto& b : f.blocks) ts.push_back(b.t_start), te.push_back(b.t_end), ns.push_back(static_cast<double>(b.samples));
      write_vector(blocks, "t_start", ts, units::time);
      write_vector(blocks, "t_end", te, units::time);
      write_vector(blocks, "samples", ns, units::dimensionless);
      auto bf = blocks.createGroup("fields");
      for (const auto& [name, a] : f.arrays) {
        const auto& spec = field_spec(name);
        std::vector<double> all;
        all.reserve(K * a.values().size());
        for (const auto& b : f.blocks) {
          const auto& ba = b.at(name);
          if (ba.values().size() != a.values().size())
            throw RuntimeError("time block field '" + name + "' has another shape than the window's");
          all.insert(all.end(), ba.values().begin(), ba.values().end());
        }
        std::vector<hsize_t> dims = {K, a.nz(), a.nx()};
        if (spec.ncomp > 1) dims.push_back(a.ncomp());
        h5::write_array(bf, name, all, dims, spec.units);
      }
    }
    if (f.snapshot.size() > 0) {
      auto snap = file.createGroup("snapshot");
      const auto& sn = f.snapshot;
      const std::vector<std::pair<const char*, const std::vector<double>*>> cols = {
          {"x", &sn.x}, {"y", &sn.y}, {"z", &sn.z}, {"radius", &sn.radius}, {"vx", &sn.vx}, {"vy", &sn.vy}, {"vz", &sn.vz}};
      for (const auto& [name, v] : cols) {
        if (v->size() != sn.size()) throw RuntimeError(std::string("snapshot column '") + name + "' has the wrong length");
        write_vector(snap, name, *v, name[0] == 'v' ? units::velocity : units::length);
      }
    }
    for (const auto& spec : field_specs())
      if (spec.required && !f.has(spec.name))
        throw RuntimeError("fields lack the required array '" + std::string(spec.name) + "'");
    h5::write_image(file, out.temp_path().string());
    // Read back before it replaces the last good one.
    verify(f, out.temp_path());
  } catch (const H5::Exception& e) {
    throw RuntimeError("cannot write fields file '" + path.string() + "': " + e.getDetailMsg() + "; the earlier file is kept");
  } catch (const RuntimeError& e) {
    throw RuntimeError("cannot write fields file '" + path.string() + "': " + e.what() + "; the earlier file is kept");
  }
  out.commit();
}

namespace {
/// A fields file is there and is HDF5 (checked before HDF5 opens it); RuntimeError naming it.
void require_hdf5_file(const std::filesystem::path& path) {
  H5::Exception::dontPrint();
  const std::string name = path.string();
  if (!std::filesystem::exists(path)) throw RuntimeError("fields file '" + name + "' does not exist");
  if (H5Fis_hdf5(name.c_str()) <= 0) throw RuntimeError("fields file '" + name + "' is not an HDF5 file (or is truncated)");
}

/// The file opened for reading, of sfsreport's format (RuntimeError, for the caller to name it).
H5::H5File open_fields_file(const std::string& name) {
  H5::H5File file(name, H5F_ACC_RDONLY);
  if (!file.attrExists("format") || get_string(file, "format") != format_name)
    throw RuntimeError("it is not an sfsreport fields file (no format=\"sfsreport-fields\")");
  return file;
}
}  // namespace

nlohmann::json read_fields_preset(const std::filesystem::path& path) {
  require_hdf5_file(path);
  const std::string name = path.string();
  try {
    const H5::H5File file = open_fields_file(name);
    nlohmann::json preset = parse_tool_json(get_string(file, "preset"), "its preset attribute");
    if (!preset.is_object()) throw RuntimeError("its preset attribute is not a JSON object");
    return preset;
  } catch (const H5::Exception& e) {
    throw RuntimeError("fields file '" + name + "' cannot be read: " + e.getDetailMsg());
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError("fields file '" + name + "' has a corrupt preset attribute: " + json_error_text(e));
  } catch (const RuntimeError& e) {
    throw RuntimeError("fields file '" + name + "': " + e.what());
  }
}

Fields read_fields(const std::filesystem::path& path) {
  require_hdf5_file(path);
  const std::string name = path.string();
  Fields f;
  try {
    const H5::H5File file = open_fields_file(name);
    const auto version = get_int(file, "schema_version");
    if (version < fields_oldest_schema_version || version > fields_schema_version)
      throw RuntimeError("its schema version is " + std::to_string(version) + "; this sfsreport reads versions " +
                         std::to_string(fields_oldest_schema_version) + " to " + std::to_string(fields_schema_version));
    f.schema_version = static_cast<int>(version);
    const auto geometry = get_string(file, "geometry");
    if (geometry != "linear" && geometry != "cylindrical")
      throw RuntimeError("unknown geometry '" + geometry + "'");
    f.grid.geometry = geometry == "linear" ? GeometryType::linear : GeometryType::cylindrical;
    f.t_start = get_double(file, "t_start");
    f.t_end = get_double(file, "t_end");
    f.samples = get_int(file, "samples");
    const auto kernel = get_string(file, "kernel");
    f.kernel = kernel == "lucy" ? KernelType::lucy
               : kernel == "gaussian" ? KernelType::gaussian
                                      : KernelType::heaviside;
    f.kernel_width = get_double(file, "kernel_width");
    f.preset = parse_tool_json(get_string(file, "preset"), "its preset attribute");
    f.provenance = parse_tool_json(get_string(file, "provenance"), "its provenance attribute");
    if (!f.preset.is_object() || !f.provenance.is_object())
      throw RuntimeError("its preset or provenance attribute is not a JSON object");

    auto grid = file.openGroup("grid");
    f.grid.x = read_vector(grid, "x");
    f.grid.z = read_vector(grid, "z");
    f.grid.spacing = get_double(grid, "spacing");
    f.grid.extent_y = get_double(grid, "extent_y");

    auto fields = file.openGroup("fields");
    for (const auto& spec : field_specs()) {
      const std::string n(spec.name);
      if (!fields.nameExists(n)) {
        if (spec.required) throw RuntimeError("it lacks the required dataset /fields/" + n);
        continue;
      }
      auto ds = fields.openDataSet(n);
      auto space = ds.getSpace();
      const int rank = space.getSimpleExtentNdims();
      hsize_t dims[3] = {0, 0, 1};
      if (rank < 2 || rank > 3) throw RuntimeError("/fields/" + n + " has rank " + std::to_string(rank));
      space.getSimpleExtentDims(dims);
      if (dims[0] != f.grid.nz() || dims[1] != f.grid.nx() || dims[2] != spec.ncomp)
        throw RuntimeError("/fields/" + n + " has shape [" + std::to_string(dims[0]) + "][" +
                           std::to_string(dims[1]) + "][" + std::to_string(dims[2]) +
                           "], the grid needs [" + std::to_string(f.grid.nz()) + "][" +
                           std::to_string(f.grid.nx()) + "][" + std::to_string(spec.ncomp) + "]");
      auto& a = f.add(n);
      a.values() = h5::read_array(fields, n);
    }
    if (version >= 2 && file.nameExists("blocks")) {
      auto blocks = file.openGroup("blocks");
      const auto K = get_int(blocks, "count");
      const auto ts = read_vector(blocks, "t_start"), te = read_vector(blocks, "t_end"), ns = read_vector(blocks, "samples");
      if (K < 1 || ts.size() != static_cast<std::size_t>(K) || te.size() != ts.size() || ns.size() != ts.size())
        throw RuntimeError("/blocks holds " + std::to_string(K) + " blocks but its time arrays disagree");
      f.blocks.resize(static_cast<std::size_t>(K));
      for (std::size_t b = 0; b < f.blocks.size(); ++b)
        f.blocks[b].t_start = ts[b], f.blocks[b].t_end = te[b], f.blocks[b].samples = static_cast<std::int64_t>(ns[b]);
      auto bf = blocks.openGroup("fields");
      for (const auto& [n, a] : f.arrays) {
        if (!bf.nameExists(n)) throw RuntimeError("it lacks the dataset /blocks/fields/" + n);
        auto ds = bf.openDataSet(n);
        auto space = ds.getSpace();
        const auto expected = static_cast<hssize_t>(static_cast<std::size_t>(K) * a.values().size());
        if (space.getSimpleExtentNpoints() != expected)
          throw RuntimeError("/blocks/fields/" + n + " has " + std::to_string(space.getSimpleExtentNpoints()) +
                             " values, " + std::to_string(expected) + " expected");
        const std::vector<double> all = h5::read_array(bf, n);
        const std::size_t m = a.values().size();
        for (std::size_t b = 0; b < f.blocks.size(); ++b) {
          CellArray c(a.nz(), a.nx(), a.ncomp());
          std::copy(all.begin() + static_cast<std::ptrdiff_t>(b * m), all.begin() + static_cast<std::ptrdiff_t>((b + 1) * m),
                    c.values().begin());
          f.blocks[b].arrays.emplace(n, std::move(c));
        }
      }
    }
    if (file.nameExists("snapshot")) {
      auto snap = file.openGroup("snapshot");
      auto& sn = f.snapshot;
      sn.x = read_vector(snap, "x"), sn.y = read_vector(snap, "y"), sn.z = read_vector(snap, "z");
      sn.radius = read_vector(snap, "radius");
      sn.vx = read_vector(snap, "vx"), sn.vy = read_vector(snap, "vy"), sn.vz = read_vector(snap, "vz");
    }
  } catch (const H5::Exception& e) {
    throw RuntimeError("fields file '" + name + "' cannot be read: " + e.getDetailMsg());
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError("fields file '" + name + "' has a corrupt preset/provenance attribute: " + json_error_text(e));
  } catch (const RuntimeError& e) {
    throw RuntimeError("fields file '" + name + "': " + e.what());
  }
  return f;
}

}  // namespace sfs
