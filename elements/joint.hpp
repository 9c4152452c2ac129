// The rigid joints (spherical, revolute, prismatic, fixed) share one class:
// a joint point and a joint frame (x, y, z = axis) fixed in each body, equal
// in the world at the start, and the primitive constraints between them.
#pragma once
#include "engine/constraint.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {

class RigidJoint : public Constraint {
 public:
  enum class Kind { Spherical, Revolute, Prismatic, Fixed };
  Kind kind = Kind::Spherical;
  Vec3 s1 = Vec3::Zero(), s2 = Vec3::Zero();       // joint point, body frames
  Mat3 F1 = Mat3::Identity(), F2 = Mat3::Identity();  // joint frame columns x, y, z, body frames
  // body2 is a point mass on a prismatic joint: it has no attitude, so only the
  // two rows across the axis remain (the point stays on body1's line).
  bool translation_only = false;

  int rows() const override;
  void evaluate(const EvalContext& ctx, ConstraintRow* rows) const override;
  Vec3 reaction_point(const EvalContext& ctx) const override {
    return ctx.body(body2).r + ctx.body(body2).R * s2;
  }
};

// Builds a joint of `kind` from its scene entry: body1, body2, at, axis, lock.
void build_rigid_joint(const ParamReader& r, ModelBuilder& b, RigidJoint::Kind kind);
// with_lock: the `lock` key of the joints with free coordinates.
std::vector<ParamSpec> rigid_joint_params(bool with_axis, bool with_lock);
// The documented channels of the joint types: the joint's own, and those of its lock.
std::vector<ChannelSpec> rigid_joint_outputs(RigidJoint::Kind kind);

// The joint's lock (joint_lock.cpp): adds the constraint JOINT.lock where the
// entry's `lock` asks for one, engaged from the start unless "released".
void add_joint_lock(const ParamReader& r, ModelBuilder& b, const RigidJoint& j);
// A lock's channels; `documented`: named lock.QUANTITY for the joint type's reference.
std::vector<ChannelSpec> joint_lock_channels(RigidJoint::Kind kind, bool documented);

}  // namespace offdyn
