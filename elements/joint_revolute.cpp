// `revolute`: hinge about an axis through the joint point (5 constraints).
#include "elements/elements.hpp"
#include "elements/joint.hpp"

namespace offdyn {

void register_revolute_joint(Registry& reg) {
  TypeInfo t;
  t.name = "revolute";
  t.category = Category::Joint;
  t.summary = "hinge about an axis through the joint point (5 constraints)";
  t.params = rigid_joint_params(true, true);
  t.outputs = rigid_joint_outputs(RigidJoint::Kind::Revolute);
  t.build = [](const ParamReader& r, ModelBuilder& b) { build_rigid_joint(r, b, RigidJoint::Kind::Revolute); };
  reg.add(std::move(t));
}

}  // namespace offdyn
