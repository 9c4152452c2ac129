// Registration of the offshore module types: the sea (environment), probes,
// Morison loads, seabed, wind and RAO vessel motion.
#pragma once
#include "engine/registry.hpp"

namespace offdyn {
void register_modules(Registry& reg);
}
