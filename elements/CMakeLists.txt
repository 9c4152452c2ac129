# Generic element types: bodies, force elements, joints and drivers.
add_library(offdyn_elements STATIC
  register.cpp body_common.cpp rigid_body.cpp point_mass.cpp kinematic_body.cpp
  spring_damper.cpp rope.cpp clearance.cpp sde.cpp bushing.cpp contact.cpp external_load.cpp
  absorber_characteristic.cpp shock_absorber.cpp winch.cpp brake.cpp roller.cpp
  joint.cpp joint_spherical.cpp joint_revolute.cpp joint_prismatic.cpp joint_fixed.cpp joint_lock.cpp
  driver_prescribed.cpp driver_prescribed_point.cpp)
target_link_libraries(offdyn_elements PUBLIC offdyn_engine)
