#pragma once
// The grains at the last sample: a .vtp point set (radius and velocity arrays) for
// ParaView, and a 3-D figure of spheres coloured by the flow velocity (diverging map
// centred on 0, colour bar titled).
#include <filesystem>

#include "core/fields.hpp"
#include "render/ratio_chart.hpp"

namespace sfs::render {

void write_snapshot_vtp(const std::filesystem::path& path, const Snapshot& s);

/// flow_component: 1 = v_y (linear cell); the cylindrical cell colours by v_phi.
void render_snapshot(const std::filesystem::path& png, const Snapshot& s, bool cylindrical, double v_scale,
                     const ChartStyle& style);

}  // namespace sfs::render
