// Keys shared by the body types: pose, velocities and markers.
#pragma once
#include "engine/model_builder.hpp"

namespace offdyn {

ParamSpec orientation_param();
ParamSpec markers_param();
// `shape`: {"box": [a, b, c]} | {"cylinder": {"diameter", "length"}} | {"sphere": {"diameter"}}.
ParamSpec shape_param(const std::string& doc);
// The shape under `key` (Kind::None if absent or not exactly one shape given).
BodyShape read_shape(const ParamReader& r, const std::string& key);
// Reports a `shape` that is not exactly one of the three.
void check_shape(const ParamReader& r, const std::string& key);
// Orientation from {"euler_zyx_deg": [yaw, pitch, roll]} or {"quaternion": [w, x, y, z]}.
Quat read_orientation(const ParamReader& r, const std::string& key);
std::map<std::string, Vec3> read_markers(const ParamReader& r, const std::string& key);

}  // namespace offdyn
