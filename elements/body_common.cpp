#include "elements/body_common.hpp"

#include <cmath>

namespace offdyn {

ParamSpec orientation_param() {
  return param("orientation", PType::Object, "initial attitude; identity if absent")
      .with({param("euler_zyx_deg", PType::Vec3, "[yaw, pitch, roll], rotations about z, y', x''").u("deg"),
             param("quaternion", PType::Numbers, "[w, x, y, z]; normalised on load").len({4})});
}

ParamSpec markers_param() {
  return param("markers", PType::Vec3Map, "named points in the body frame").u("m");
}

ParamSpec shape_param(const std::string& doc) {
  return param("shape", PType::Object, doc)
      .with({param("box", PType::Vec3, "edge lengths along x, y, z").u("m").gt(0),
             param("cylinder", PType::Object, "solid cylinder along body z")
                 .with({param("diameter", PType::Number, "diameter").u("m").gt(0).req(),
                        param("length", PType::Number, "length").u("m").gt(0).req()}),
             param("sphere", PType::Object, "solid sphere")
                 .with({param("diameter", PType::Number, "diameter").u("m").gt(0).req()})});
}

BodyShape read_shape(const ParamReader& r, const std::string& key) {
  BodyShape out;
  if (!r.has(key)) return out;
  const ParamReader s = r.sub(key);
  if (s.has("box") + s.has("cylinder") + s.has("sphere") != 1) return out;  // the caller reports it
  if (s.has("box")) {
    out.kind = BodyShape::Kind::Box, out.size = s.vec3("box");
  } else if (s.has("cylinder")) {
    const ParamReader c = s.sub("cylinder");
    out.kind = BodyShape::Kind::Cylinder, out.size = Vec3(c.number("diameter"), c.number("length"), 0);
  } else {
    out.kind = BodyShape::Kind::Sphere, out.size = Vec3(s.sub("sphere").number("diameter"), 0, 0);
  }
  return out;
}

// A drawing-only shape: exactly one of the three, as for a rigid body.
void check_shape(const ParamReader& r, const std::string& key) {
  if (!r.has(key)) return;
  const ParamReader s = r.sub(key);
  const int given = s.has("box") + s.has("cylinder") + s.has("sphere");
  if (given != 1) s.error("", "give exactly one of box, cylinder, sphere", std::to_string(given) + " shapes", "one shape");
}

Quat read_orientation(const ParamReader& r, const std::string& key) {
  if (!r.has(key)) return Quat::Identity();
  const ParamReader o = r.sub(key);
  if (o.has("euler_zyx_deg") && o.has("quaternion")) {
    o.error("", "give euler_zyx_deg or quaternion, not both");
    return Quat::Identity();
  }
  if (o.has("quaternion")) {
    const auto q = o.numbers("quaternion");
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 1e-12)) {
      o.error("quaternion", "quaternion of zero length", "[0, 0, 0, 0]", "a non-zero quaternion");
      return Quat::Identity();
    }
    return Quat(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
  }
  const Vec3 e = o.vec3("euler_zyx_deg") * (M_PI / 180.0);
  return Quat(euler_zyx_to_matrix(e[0], e[1], e[2]));
}

std::map<std::string, Vec3> read_markers(const ParamReader& r, const std::string& key) {
  std::map<std::string, Vec3> out;
  const json& m = r.raw(key);
  if (!m.is_object()) return out;
  for (const auto& [name, v] : m.items()) {
    Vec3 p = Vec3::Zero();
    std::string err;
    for (int i = 0; i < 3 && v.is_array() && v.size() == 3; ++i) r.parameters().to_number(v[i], p[i], err);
    out[name] = p;
  }
  return out;
}

}  // namespace offdyn
