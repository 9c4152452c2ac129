// Keys shared by the body types: pose, velocities and markers.
#pragma once
#include "engine/model_builder.hpp"

namespace offdyn {

ParamSpec orientation_param();
ParamSpec markers_param();
// Orientation from {"euler_zyx_deg": [yaw, pitch, roll]} or {"quaternion": [w, x, y, z]}.
Quat read_orientation(const ParamReader& r, const std::string& key);
std::map<std::string, Vec3> read_markers(const ParamReader& r, const std::string& key);

}  // namespace offdyn
