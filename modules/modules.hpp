// Registration functions of the offshore module types.
#pragma once
#include "engine/registry.hpp"

namespace offdyn {

void register_probe(Registry& reg);
void register_morison(Registry& reg);
void register_seabed(Registry& reg);
void register_wind(Registry& reg);
void register_rao_motion(Registry& reg);

}  // namespace offdyn
