// The registry with every built-in type, as the program and the tests use it.
#pragma once
#include "engine/registry.hpp"

namespace offdyn {
void register_builtin_types(Registry& reg);
}
