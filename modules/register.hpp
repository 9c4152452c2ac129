// Registration of the offshore module types (none yet in this version).
#pragma once
#include "engine/registry.hpp"

namespace offdyn {
void register_modules(Registry& reg);
}
