// Registration of the engine's own time functions.
#pragma once
#include "engine/registry.hpp"

namespace offdyn {

void register_harmonic_motion(Registry& reg);
void register_expr_motion(Registry& reg);
void register_table_motion(Registry& reg);

inline void register_motions(Registry& reg) {
  register_harmonic_motion(reg);
  register_expr_motion(reg);
  register_table_motion(reg);
}

}  // namespace offdyn
