// `prismatic`: slider along an axis, no relative rotation (5 constraints).
#include "elements/elements.hpp"
#include "elements/joint.hpp"

namespace offdyn {

void register_prismatic_joint(Registry& reg) {
  TypeInfo t;
  t.name = "prismatic";
  t.category = Category::Joint;
  t.summary = "slider along an axis, no relative rotation (5 constraints)";
  t.params = rigid_joint_params(true, true);
  t.outputs = rigid_joint_outputs(RigidJoint::Kind::Prismatic);
  t.build = [](const ParamReader& r, ModelBuilder& b) { build_rigid_joint(r, b, RigidJoint::Kind::Prismatic); };
  reg.add(std::move(t));
}

}  // namespace offdyn
