# Generic element types: bodies and force elements (joints arrive with the DAE solvers).
add_library(offdyn_elements STATIC
  register.cpp body_common.cpp rigid_body.cpp point_mass.cpp kinematic_body.cpp
  spring_damper.cpp rope.cpp clearance.cpp bushing.cpp contact.cpp external_load.cpp
  absorber_characteristic.cpp shock_absorber.cpp)
target_link_libraries(offdyn_elements PUBLIC offdyn_engine)
