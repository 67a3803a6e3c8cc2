#pragma once
// Flat frictional walls (LAMMPS fix wall/gran hertz/history with xplane/yplane/zplane):
// an infinitely large, infinitely heavy body, optionally sliding in its own plane.
#include <string>

namespace sfs::sim {

struct PlaneWall {
  std::string name;
  int axis = 2;           ///< 0, 1, 2: the wall is the plane x_axis = position
  double position = 0.0;  ///< [d]
  int side = 1;           ///< +1: grains live at x_axis > position; -1: below it
  double velocity[3] = {0.0, 0.0, 0.0};  ///< tangential velocity of the wall [d/t0]
};

}  // namespace sfs::sim
