#pragma once
// Small HDF5 helpers shared by the fields.h5 and analysis.h5 writers and readers.
#include <H5Cpp.h>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sfs::h5 {

void put_string(H5::H5Object& obj, const std::string& name, const std::string& value);
void put_double(H5::H5Object& obj, const std::string& name, double value);
void put_int(H5::H5Object& obj, const std::string& name, std::int64_t value);
[[nodiscard]] std::string get_string(const H5::H5Object& obj, const std::string& name);
[[nodiscard]] double get_double(const H5::H5Object& obj, const std::string& name);
[[nodiscard]] std::int64_t get_int(const H5::H5Object& obj, const std::string& name);

/// A dataset of doubles with the given dimensions and a units attribute.
void write_array(H5::Group& g, const std::string& name, const std::vector<double>& v,
                 const std::vector<hsize_t>& dims, std::string_view units);

}  // namespace sfs::h5
