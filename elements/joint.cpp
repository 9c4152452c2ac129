#include "elements/joint.hpp"

#include <tuple>

namespace offdyn {

int RigidJoint::rows() const {
  switch (kind) {
    case Kind::Spherical: return 3;
    case Kind::Revolute: return 5;
    case Kind::Prismatic: return translation_only ? 2 : 5;
    case Kind::Fixed: return 6;
  }
  return 0;
}

void RigidJoint::evaluate(const EvalContext& ctx, ConstraintRow* p) const {
  const Vec3 x1 = F1.col(0), y1 = F1.col(1), z1 = F1.col(2);
  const Vec3 x2 = F2.col(0), y2 = F2.col(1), z2 = F2.col(2);
  switch (kind) {
    case Kind::Spherical:
      primitive::coincident(ctx, body1, s1, body2, s2, p);
      break;
    case Kind::Revolute:  // point + axis z2 kept along z1
      primitive::coincident(ctx, body1, s1, body2, s2, p);
      primitive::perpendicular(ctx, body1, z1, body2, x2, p + 3);
      primitive::perpendicular(ctx, body1, z1, body2, y2, p + 4);
      break;
    case Kind::Prismatic:  // slide along z1 only, no relative rotation
      primitive::along(ctx, body1, x1, s1, body2, s2, 0, 0, 0, p);
      primitive::along(ctx, body1, y1, s1, body2, s2, 0, 0, 0, p + 1);
      if (translation_only) break;
      primitive::perpendicular(ctx, body1, z1, body2, x2, p + 2);
      primitive::perpendicular(ctx, body1, z1, body2, y2, p + 3);
      primitive::perpendicular(ctx, body1, x1, body2, y2, p + 4);
      break;
    case Kind::Fixed:
      primitive::coincident(ctx, body1, s1, body2, s2, p);
      primitive::perpendicular(ctx, body1, z1, body2, x2, p + 3);
      primitive::perpendicular(ctx, body1, z1, body2, y2, p + 4);
      primitive::perpendicular(ctx, body1, x1, body2, y2, p + 5);
      break;
  }
  (void)z2;
}

std::vector<ParamSpec> rigid_joint_params(bool with_axis, bool with_lock) {
  std::vector<ParamSpec> p = {
      param("body1", PType::BodyName, "first body (ground allowed)").req(),
      param("body2", PType::BodyName, "second body").req(),
      param("at", PType::Point, "joint point at the start: [x, y, z] world or \"body.marker\"; default: body2's origin")};
  if (with_axis) {
    p.push_back(param("axis", PType::Vec3, "joint axis at the start").def({0, 0, 1}));
    p.push_back(param("axis_frame", PType::Choice, "axes the axis is given in").one_of({"world", "body1", "body2"})
                    .def("world"));
  }
  if (with_lock)
    p.push_back(param("lock", PType::Any, "true, false or \"released\": true locks the joint's free coordinates "
                      "(a constraint NAME.lock that stages release and engage; engaged, it holds the joint where it "
                      "is); \"released\": the lock starts released").def(false));
  return p;
}

std::vector<ChannelSpec> rigid_joint_outputs(RigidJoint::Kind kind) {
  std::vector<ChannelSpec> c = RigidJoint().channels();
  if (kind != RigidJoint::Kind::Fixed)
    for (auto& l : joint_lock_channels(kind, true)) c.push_back(std::move(l));
  return c;
}

void build_rigid_joint(const ParamReader& r, ModelBuilder& b, RigidJoint::Kind kind) {
  auto j = new_element<RigidJoint>(r);
  j->kind = kind;
  j->body1 = b.body(r.str("body1"), r.ptr("body1"));
  j->body2 = b.body(r.str("body2"), r.ptr("body2"));
  if (b.failed(r.str("body1")) || b.failed(r.str("body2"))) return;  // that body's own error says why
  if (j->body1 == j->body2) {
    r.error("body2", "a joint needs two different bodies", "\"" + r.str("body2") + "\"", "another body");
    return;
  }
  const BodyDef &B1 = b.model().bodies[j->body1], &B2 = b.model().bodies[j->body2];
  if (!B1.dynamic() && !B2.dynamic())
    r.error("", "a joint between two bodies that cannot move does nothing", "", "at least one rigid or point_mass body");
  const Vec3 r1 = b.initial_position({j->body1, Vec3::Zero()}), r2 = b.initial_position({j->body2, Vec3::Zero()});
  Vec3 at = r2;
  if (r.has("at")) {
    const auto p = b.point(r, "at");
    if (!p) return;
    at = b.initial_position(*p);
  }
  const Mat3 R1 = b.initial_rotation(j->body1), R2 = b.initial_rotation(j->body2);
  Vec3 axis = Vec3::UnitZ();
  if (r.has("axis")) {
    axis = r.vec3("axis");
    if (axis.norm() < 1e-12) {
      r.error("axis", "axis has zero length", "[0, 0, 0]", "a non-zero direction");
      return;
    }
    const std::string f = r.str("axis_frame");
    axis = (f == "body1" ? R1 : f == "body2" ? R2 : Mat3::Identity()) * axis.normalized();
  }
  // A joint frame with z along the axis, the same in the world for both bodies at the start.
  Mat3 W;
  const Vec3 z = axis.normalized();
  const Vec3 h = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = (h - h.dot(z) * z).normalized();
  W.col(0) = x;
  W.col(1) = z.cross(x);
  W.col(2) = z;
  if (kind == RigidJoint::Kind::Fixed || kind == RigidJoint::Kind::Spherical) W.setIdentity();
  j->s1 = R1.transpose() * (at - r1);
  j->s2 = R2.transpose() * (at - r2);
  j->F1 = R1.transpose() * W;
  j->F2 = R2.transpose() * W;
  // A point mass has no attitude to lock: it takes spherical joints at its
  // centre, and a prismatic joint as body2 (a point on body1's line).
  using K = RigidJoint::Kind;
  if (kind == K::Prismatic && B2.kind == BodyKind::PointMass && B1.kind != BodyKind::PointMass) {
    const Vec3 off = r2 - at, across = off - off.dot(z) * z;
    if (across.norm() > 1e-9 * (1 + off.norm()))
      r.error(r.has("at") ? "at" : "body2", "a point mass on a prismatic joint must lie on the joint's line",
              std::to_string(across.norm()) + " m from the line through 'at' along the axis", "0 m");
    j->translation_only = true;  // the joint point moves onto the point mass: the slide is 0 at the start
    j->s1 = R1.transpose() * (r2 - r1);
    j->s2.setZero();
  }
  for (const auto& [key, B, s] : {std::tuple{"body1", &B1, j->s1}, std::tuple{"body2", &B2, j->s2}}) {
    if (B->kind != BodyKind::PointMass || j->translation_only) continue;
    const std::string found = "\"" + B->name + "\" (point_mass)";
    if (kind == K::Prismatic) {
      if (std::string(key) == "body1")
        r.error(key, "a line fixed in a point mass has no direction: make the point mass body2 of the prismatic joint",
                found, "a rigid or kinematic body1 and the point mass as body2");
    } else if (kind == K::Revolute)
      r.error(key, "a point mass on a revolute joint is a spherical joint (it has no attitude to turn): use 'spherical'",
              found, "a rigid body, or type spherical");
    else if (kind == K::Fixed)
      r.error(key, "a point mass has no attitude to fix: a fixed joint on it is a spherical joint, use 'spherical'",
              found, "a rigid body, or type spherical");
    else if (s.norm() > 1e-12)
      r.error(key, "a point mass takes a spherical joint only at its own position", found,
              "'at' at the point mass, or a rigid body");
  }
  const RigidJoint joint = *j;
  b.add_constraint(std::move(j));
  add_joint_lock(r, b, joint);
}

}  // namespace offdyn
