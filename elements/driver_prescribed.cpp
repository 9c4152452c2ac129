// `prescribed`: a revolute joint's angle or a prismatic joint's slide
// follows a scalar motion (the crane's slew and luffing drives). One
// constraint row; its multiplier is the drive torque or force.
#include "elements/elements.hpp"
#include "elements/joint.hpp"

namespace offdyn {
namespace {

class PrescribedJoint : public Constraint {
 public:
  RigidJoint joint;  // copy of the driven joint's frames
  const Motion* motion = nullptr;

  int rows() const override { return 1; }
  void evaluate(const EvalContext& ctx, ConstraintRow* p) const override {
    const ScalarSample s = motion->scalar(ctx.t);
    if (joint.kind == RigidJoint::Kind::Revolute)
      primitive::angle(ctx, body1, joint.F1.col(0), joint.F1.col(2), body2, joint.F2.col(0), s.value, s.rate,
                       s.accel, p);
    else
      primitive::along(ctx, body1, joint.F1.col(2), joint.s1, body2, joint.s2, s.value, s.rate, s.accel, p);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"reaction", 1, "N or N m", "drive force (prismatic) or torque (revolute) on body2 along the axis"},
            {"reaction_local", 3, "N", "force on body2, body1 axes"},
            {"moment", 3, "N m", "moment on body2 about the joint point, world"}};
  }
  void outputs(const EvalContext& ctx, const ConstraintRow* rows, const double* lambda, double* out) const override {
    double full[9];
    Constraint::outputs(ctx, rows, lambda, full);
    out[0] = -lambda[0];  // J2 is the unit axis: the generalised force on body2 is -lambda along it
    for (int i = 0; i < 6; ++i) out[1 + i] = full[3 + i];
  }
  Vec3 reaction_point(const EvalContext& ctx) const override { return joint.reaction_point(ctx); }
};

void build(const ParamReader& r, ModelBuilder& b) {
  auto d = new_element<PrescribedJoint>(r);
  const Constraint* c = b.constraint(r.str("joint"), r.ptr("joint"));
  d->motion = b.motion(r.str("motion"), r.ptr("motion"), false);
  if (!c || !d->motion) return;
  const auto* j = dynamic_cast<const RigidJoint*>(c);
  if (!j || (j->kind != RigidJoint::Kind::Revolute && j->kind != RigidJoint::Kind::Prismatic)) {
    r.error("joint", "only a revolute or prismatic joint has a coordinate to prescribe", "\"" + c->name + "\" (" + c->type + ")",
            "a revolute or prismatic joint");
    return;
  }
  d->joint = *j;
  d->body1 = j->body1;
  d->body2 = j->body2;
  b.add_constraint(std::move(d));
}

}  // namespace

void register_prescribed_driver(Registry& reg) {
  TypeInfo t;
  t.name = "prescribed";
  t.category = Category::Joint;
  t.summary = "drives a revolute joint's angle or a prismatic joint's slide (0 at the start) with a scalar motion";
  t.params = {param("joint", PType::String, "the revolute or prismatic joint driven").req(),
              param("motion", PType::MotionName, "scalar motion: angle (rad) or slide (m)").req()};
  t.outputs = PrescribedJoint().channels();
  t.pass = 1;  // after the joints it refers to
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
