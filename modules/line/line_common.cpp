#include "modules/line/line_common.hpp"

#include <cmath>

#include "elements/joint.hpp"

namespace offdyn {

Quat frame_along(const Vec3& t) {
  const Vec3 x = t.normalized();
  const Vec3 ref = std::abs(x.z()) < 0.99 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 z = (ref - ref.dot(x) * x).normalized();
  Mat3 R;
  R.col(0) = x, R.col(1) = z.cross(x), R.col(2) = z;
  return Quat(R);
}

std::vector<Vec3> resample(const std::vector<Vec3>& path, int N) {
  std::vector<double> s{0};
  for (std::size_t i = 1; i < path.size(); ++i) s.push_back(s.back() + (path[i] - path[i - 1]).norm());
  std::vector<Vec3> out;
  std::size_t seg = 1;
  for (int k = 0; k <= N; ++k) {
    const double sk = s.back() * k / N;
    while (seg + 1 < path.size() && s[seg] < sk) ++seg;
    const double f = s[seg] > s[seg - 1] ? (sk - s[seg - 1]) / (s[seg] - s[seg - 1]) : 0.0;
    out.push_back(path[seg - 1] + f * (path[seg] - path[seg - 1]));
  }
  return out;
}

bool read_polyline(const ParamReader& r, std::vector<Vec3>& path, double& length) {
  if (r.has("path") == (r.has("from") || r.has("to"))) {
    r.error("", "give 'from' and 'to', or a 'path'", "", "the initial geometry of the " + r.str("type"));
    return false;
  }
  if (r.has("path")) {
    path = r.vec3_list("path");
    if (path.size() < 2) {
      r.error("path", "a path needs at least two points", std::to_string(path.size()));
      return false;
    }
  } else {
    if (!r.has("from") || !r.has("to")) {
      r.error(r.has("from") ? "to" : "from", "a " + r.str("type") + " needs both 'from' and 'to'");
      return false;
    }
    path = {r.vec3("from"), r.vec3("to")};
  }
  length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  if (length <= 0) {
    r.error("to", "the " + r.str("type") + " has zero length", "", "two different end points");
    return false;
  }
  return true;
}

const std::vector<ParamSpec>& end_fields() {
  static const std::vector<ParamSpec> f = {
      param("joint", PType::Choice, "free end, pinned (spherical) or clamped (fixed)").one_of({"free", "spherical", "fixed"}).def("free"),
      param("body", PType::BodyName, "the body it is joined to").def("ground"),
      param("point", PType::Vec3, "joint point, body frame; default where the end starts").u("m")};
  return f;
}

void add_end(const ParamReader& e, ModelBuilder& b, const std::string& name, int elem, const Vec3& local,
             const Vec3& where) {
  const std::string kind = e.str("joint");
  if (kind == "free") return;
  auto j = std::make_unique<RigidJoint>();
  j->name = name;
  j->type = kind;
  j->pointer = e.pointer();
  j->kind = kind == "fixed" ? RigidJoint::Kind::Fixed : RigidJoint::Kind::Spherical;
  j->body1 = b.body(e.str("body"), e.ptr("body"));
  j->body2 = elem;
  const Mat3 R1 = b.initial_rotation(j->body1), R2 = b.initial_rotation(elem);
  const Vec3 r1 = b.initial_position({j->body1, Vec3::Zero()});
  j->s1 = e.has("point") ? e.vec3("point") : Vec3(R1.transpose() * (where - r1));
  j->s2 = local;
  j->F1 = R1.transpose();  // world axes at the start, in each body
  j->F2 = R2.transpose();
  b.add_constraint(std::move(j));
}

std::vector<ParamSpec> hydro_fields() {
  return {param("cd_normal", PType::Number, "drag across the axis").ge(0).def(0.0),
          param("cd_tangential", PType::Number, "drag along the axis (area pi D l)").ge(0).def(0.0),
          param("ca_normal", PType::Number, "added mass across the axis").ge(0).def(0.0),
          param("ca_tangential", PType::Number, "added mass along the axis").ge(0).def(0.0)};
}

MorisonSpec piece_morison(const ParamReader& r, const Vec3& gravity, const Environment& env, const LineSection& sec,
                          int body, const Vec3& from, const Vec3& to) {
  const ParamReader hydro = r.sub("hydro");
  MorisonSpec ms;
  ms.body = body;
  ms.from = from, ms.to = to;
  ms.D = sec.diameter, ms.area = sec.outer_area();
  ms.cdn = hydro.number("cd_normal"), ms.cdt = hydro.number("cd_tangential");
  ms.can = hydro.number("ca_normal"), ms.cat = hydro.number("ca_tangential");
  ms.buoyancy = r.flag("buoyancy");
  ms.segments = 1;
  ms.gravity = gravity;
  ms.env = &env;
  return ms;
}

bool read_seabed_contact(const ParamReader& r, const Environment& env, double& z_bed) {
  const bool seabed = r.flag("seabed_contact");
  if (seabed && !std::isfinite(env.water_depth))
    r.error("seabed_contact", "seabed contact needs a finite water depth", "true", "environment.water.depth");
  if (seabed && env.seabed.stiffness <= 0) r.error("seabed_contact", "seabed contact needs environment.seabed.stiffness > 0");
  z_bed = seabed ? env.seabed_z() + r.number("seabed_offset") : -INFINITY;
  return seabed;
}

SeabedSpec piece_seabed(const ParamReader& r, const Environment& env, int body, std::vector<Vec3> points,
                        double length) {
  SeabedSpec ss;
  ss.body = body;
  ss.points = std::move(points);
  ss.length = length;
  ss.offset = r.number("seabed_offset");
  ss.k = env.seabed.stiffness, ss.c = env.seabed.damping;
  ss.mu_a = env.seabed.friction_axial, ss.mu_l = env.seabed.friction_lateral;
  ss.v_slip = env.seabed.slip_velocity;
  ss.z_bed = env.seabed_z();
  return ss;
}

}  // namespace offdyn
