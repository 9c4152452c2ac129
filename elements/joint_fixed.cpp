// `fixed`: weld: no relative motion (6 constraints).
#include "elements/elements.hpp"
#include "elements/joint.hpp"

namespace offdyn {

void register_fixed_joint(Registry& reg) {
  TypeInfo t;
  t.name = "fixed";
  t.category = Category::Joint;
  t.summary = "weld: no relative motion (6 constraints)";
  t.params = rigid_joint_params(false, false);
  t.outputs = rigid_joint_outputs(RigidJoint::Kind::Fixed);
  t.build = [](const ParamReader& r, ModelBuilder& b) { build_rigid_joint(r, b, RigidJoint::Kind::Fixed); };
  reg.add(std::move(t));
}

}  // namespace offdyn
