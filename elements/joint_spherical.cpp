// `spherical`: ball joint: the joint point is common to both bodies (3 constraints).
#include "elements/elements.hpp"
#include "elements/joint.hpp"

namespace offdyn {

void register_spherical_joint(Registry& reg) {
  TypeInfo t;
  t.name = "spherical";
  t.category = Category::Joint;
  t.summary = "ball joint: the joint point is common to both bodies (3 constraints)";
  t.params = rigid_joint_params(false, true);
  t.outputs = rigid_joint_outputs(RigidJoint::Kind::Spherical);
  t.build = [](const ParamReader& r, ModelBuilder& b) { build_rigid_joint(r, b, RigidJoint::Kind::Spherical); };
  reg.add(std::move(t));
}

}  // namespace offdyn
