// Registration of the time integrators.
#pragma once
#include "engine/registry.hpp"

namespace offdyn {

void register_rk4(Registry& reg);
void register_dopri5(Registry& reg);
void register_static_solver(Registry& reg);
void register_generalized_alpha(Registry& reg);
void register_idas(Registry& reg);

inline void register_solvers(Registry& reg) {
  register_rk4(reg);
  register_dopri5(reg);
  register_static_solver(reg);
  register_generalized_alpha(reg);
  register_idas(reg);
}

}  // namespace offdyn
