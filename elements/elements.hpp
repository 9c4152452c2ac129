// Registration of the generic element types (one function per element file).
#pragma once
#include "engine/registry.hpp"

namespace offdyn {

void register_rigid_body(Registry& reg);
void register_point_mass(Registry& reg);
void register_kinematic_body(Registry& reg);  // kinematic and ground
void register_spring_damper(Registry& reg);
void register_rope(Registry& reg);
void register_clearance(Registry& reg);
void register_bushing(Registry& reg);
void register_contact(Registry& reg);
void register_external_load(Registry& reg);
void register_shock_absorber(Registry& reg);
void register_winch(Registry& reg);
void register_brake(Registry& reg);
void register_roller(Registry& reg);
void register_spherical_joint(Registry& reg);
void register_revolute_joint(Registry& reg);
void register_prismatic_joint(Registry& reg);
void register_fixed_joint(Registry& reg);
void register_prescribed_driver(Registry& reg);
void register_prescribed_point_driver(Registry& reg);

// Every generic element type; called once by the program and the tests.
void register_elements(Registry& reg);

}  // namespace offdyn
