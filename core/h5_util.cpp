#include "core/h5_util.hpp"

#include <algorithm>

namespace sfs::h5 {

void put_string(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(value.size(), 1));
  auto a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value.empty() ? std::string(" ") : value);
}
void put_double(H5::H5Object& obj, const std::string& name, double value) {
  auto a = obj.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}
void put_int(H5::H5Object& obj, const std::string& name, std::int64_t value) {
  auto a = obj.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}
std::string get_string(const H5::H5Object& obj, const std::string& name) {
  auto a = obj.openAttribute(name);
  std::string s;
  a.read(a.getStrType(), s);
  return s == " " ? std::string() : s;
}
double get_double(const H5::H5Object& obj, const std::string& name) {
  double v = 0;
  obj.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}
std::int64_t get_int(const H5::H5Object& obj, const std::string& name) {
  std::int64_t v = 0;
  obj.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
  return v;
}

void write_array(H5::Group& g, const std::string& name, const std::vector<double>& v,
                 const std::vector<hsize_t>& dims, std::string_view units) {
  auto ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE,
                            H5::DataSpace(static_cast<int>(dims.size()), dims.data()));
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  put_string(ds, "units", std::string(units));
}

}  // namespace sfs::h5
