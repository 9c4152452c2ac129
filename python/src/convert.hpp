// JSON and the registry as Python data, for offdyn._core.
#pragma once
#include <pybind11/pybind11.h>

#include "engine/registry.hpp"

namespace offdyn {

// null, booleans, numbers, strings, arrays and objects as None, bool, int or
// float, str, list and dict.
pybind11::object json_to_python(const json& v);

// offdyn.types(): {"environment": {...}, "body": {"rigid": {...}, ...}, ...}
// with every parameter's type, unit, bounds, default and doc.
pybind11::dict registry_to_python(const Registry& reg);

}  // namespace offdyn
