#include "elements/elements.hpp"

namespace offdyn {

void register_elements(Registry& reg) {
  register_rigid_body(reg);
  register_point_mass(reg);
  register_kinematic_body(reg);
  register_spring_damper(reg);
  register_rope(reg);
  register_clearance(reg);
  register_bushing(reg);
  register_contact(reg);
  register_external_load(reg);
  register_shock_absorber(reg);
  register_winch(reg);
  register_brake(reg);
  register_roller(reg);
  register_spherical_joint(reg);
  register_revolute_joint(reg);
  register_prismatic_joint(reg);
  register_fixed_joint(reg);
  register_prescribed_driver(reg);
  register_prescribed_point_driver(reg);
}

}  // namespace offdyn
