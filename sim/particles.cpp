#include "sim/particles.hpp"

namespace sfs::sim {

namespace {
/// v in the order perm gives; scratch (of v's own type, so that the two swap) is left holding v's old order.
template <class Column>
void apply(Column& v, const std::vector<std::size_t>& perm, Column& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < perm.size(); ++k) scratch[k] = v[perm[k]];
  v.swap(scratch);
}
}  // namespace

std::size_t Particles::add(double px, double py, double pz, double r, double m, std::uint8_t wall_part) {
  const std::size_t i = size();
  x.push_back(px), y.push_back(py), z.push_back(pz);
  for (auto* v : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) v->push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  x0.push_back(px), y0.push_back(py), z0.push_back(pz);
  id.push_back(static_cast<std::int64_t>(i));
  part.push_back(wall_part);
  return i;
}

void Particles::permute(const std::vector<std::size_t>& perm) {
  CacheAlignedVector<double> sd;
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &mass, &x0, &y0, &z0})
    apply(*v, perm, sd);
  CacheAlignedVector<std::int64_t> si;
  apply(id, perm, si);
  CacheAlignedVector<std::uint8_t> su;
  apply(part, perm, su);
}

void Particles::reserve(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &mass, &x0, &y0, &z0})
    v->reserve(n);
  id.reserve(n);
  part.reserve(n);
}

}  // namespace sfs::sim
