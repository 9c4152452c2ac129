// A joint's lock (`"lock": true` on a revolute, prismatic or spherical
// joint): the rows that fix the joint's free coordinates, a constraint of its
// own named JOINT.lock, so that stages release and engage it. Engaged by a
// stage, it holds the coordinates where they are then (holds_where_engaged).
#include <cmath>

#include "elements/joint.hpp"

namespace offdyn {
namespace {

Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

class JointLock : public Constraint {
 public:
  RigidJoint joint;  // copy of the locked joint's frames

  int rows() const override { return joint.kind == RigidJoint::Kind::Spherical ? 3 : 1; }
  bool holds_where_engaged() const override { return true; }

  void evaluate(const EvalContext& ctx, ConstraintRow* p) const override {
    const Mat3 &F1 = joint.F1, &F2 = joint.F2;
    switch (joint.kind) {
      case RigidJoint::Kind::Revolute:  // the hinge angle
        primitive::angle(ctx, body1, F1.col(0), F1.col(2), body2, F2.col(0), 0, 0, 0, p);
        break;
      case RigidJoint::Kind::Prismatic:  // the slide along the axis
        primitive::along(ctx, body1, F1.col(2), joint.s1, body2, joint.s2, 0, 0, 0, p);
        break;
      default:
        relative_rotation(ctx, p);
        break;
    }
  }

  // Spherical: phi = 2 e, e the vector part of the joint frames' relative
  // rotation q = A1^T A2 (w >= 0), about the rotation vector for small
  // angles and one to one up to half a turn. With Omega = A1^T (w2 - w1)
  // the relative angular velocity in A1's axes, e' = B Omega with
  // B = (w I - [e]x)/2 (q' = (0, Omega) q / 2), invertible while w > 0;
  // phi'' = 2 B Omega' + 2 B' Omega, Omega' = A1^T (w2' - w1') - A1^T (w1 x (w2 - w1)).
  void relative_rotation(const EvalContext& ctx, ConstraintRow* p) const {
    const BodyKin &k1 = ctx.body(body1), &k2 = ctx.body(body2);
    const Mat3 A1 = k1.R * joint.F1, A2 = k2.R * joint.F2;
    Eigen::Quaterniond q(Mat3(A1.transpose() * A2));
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Vec3 e = q.vec();
    const Mat3 B = 0.5 * (q.w() * Mat3::Identity() - skew(e));
    const Mat3 G = 2 * B * A1.transpose();  // d phi / dt = G (w2 - w1)
    const Vec3 Om = A1.transpose() * (k2.w - k1.w);
    const Vec3 ed = B * Om;
    const double wd = -0.5 * Om.dot(e);
    const Vec3 gamma = G * k1.w.cross(k2.w - k1.w) - (wd * Om - ed.cross(Om));
    for (int i = 0; i < 3; ++i) {
      p[i].phi = 2 * e[i];
      p[i].rate = 0;
      p[i].gamma = gamma[i];
      for (int j = 0; j < 3; ++j) p[i].J1[j] = p[i].J2[j] = 0, p[i].J1[3 + j] = -G(i, j), p[i].J2[3 + j] = G(i, j);
    }
  }

  std::vector<ChannelSpec> channels() const override { return joint_lock_channels(joint.kind, false); }
  void outputs(const EvalContext& ctx, const ConstraintRow* rows, const double* lambda, double* out) const override {
    Vec3 F, M;
    resultant_on_body2(rows, lambda, F, M);
    const Vec3 Mj = M - (reaction_point(ctx) - ctx.body(body2).r).cross(F);
    const Mat3 A1 = ctx.body(body1).R * joint.F1;
    int n = 0;
    if (joint.kind == RigidJoint::Kind::Spherical) {
      const Vec3 Ml = A1.transpose() * Mj;
      for (int i = 0; i < 3; ++i) out[n++] = Ml[i];
    } else {
      out[n++] = A1.col(2).dot(joint.kind == RigidJoint::Kind::Revolute ? Mj : F);
    }
    for (int i = 0; i < 3; ++i) out[n + i] = F[i], out[n + 3 + i] = Mj[i];
  }
  Vec3 reaction_point(const EvalContext& ctx) const override { return joint.reaction_point(ctx); }
};

}  // namespace

std::vector<ChannelSpec> joint_lock_channels(RigidJoint::Kind kind, bool documented) {
  const std::string pre = documented ? "lock." : "";
  const std::string with = documented ? "with `lock`: " : "";
  std::vector<ChannelSpec> c;
  if (kind == RigidJoint::Kind::Spherical)
    c.push_back({pre + "reaction", 3, "N m", with + "the lock's moment on body2, body1's joint axes (the world's at the start)"});
  else if (kind == RigidJoint::Kind::Revolute)
    c.push_back({pre + "reaction", 1, "N m", with + "the lock's moment on body2 about the joint axis"});
  else
    c.push_back({pre + "reaction", 1, "N", with + "the lock's force on body2 along the joint axis"});
  c.push_back({pre + "force", 3, "N", with + "the lock's force on body2, world"});
  c.push_back({pre + "moment", 3, "N m", with + "the lock's moment on body2 about the joint point, world"});
  return c;
}

void add_joint_lock(const ParamReader& r, ModelBuilder& b, const RigidJoint& j) {
  if (!r.has("lock")) return;
  const json& v = r.raw("lock");
  const bool released = v.is_string() && v.get<std::string>() == "released";
  if (!v.is_boolean() && !released) {
    r.error("lock", "a lock is true, false or \"released\"", short_dump(v),
            "true (locked from the start), \"released\" (a later stage engages it) or false (no lock)");
    return;
  }
  if (v.is_boolean() && !v.get<bool>()) return;
  const auto& bodies = b.model().bodies;
  if (j.kind == RigidJoint::Kind::Spherical &&
      (bodies[j.body1].kind == BodyKind::PointMass || bodies[j.body2].kind == BodyKind::PointMass)) {
    r.error("lock", "a point mass has no attitude for a spherical joint's lock to hold", short_dump(v),
            "a spherical joint between rigid bodies, or no lock");
    return;
  }
  auto lock = std::make_unique<JointLock>();
  lock->joint = j;
  lock->name = j.name + ".lock";
  lock->type = "lock";
  lock->pointer = r.ptr("lock");
  lock->body1 = j.body1;
  lock->body2 = j.body2;
  lock->starts_enabled = !released;
  b.add_constraint(std::move(lock));
}

}  // namespace offdyn
