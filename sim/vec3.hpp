#pragma once
// A plain 3-vector of doubles for the engine's per-object values (pour sites, wall forces,
// a contact's inputs). The hot loops keep structure-of-arrays storage instead.

namespace sfs::sim {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

}  // namespace sfs::sim
