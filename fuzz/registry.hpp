// The registry of every built-in type, built once for all inputs of a fuzz target.
#pragma once
#include "cli/setup.hpp"

namespace offdyn::fuzz {
inline const Registry& registry() {
  static Registry reg = [] {
    Registry r;
    register_builtin_types(r);
    return r;
  }();
  return reg;
}
}  // namespace offdyn::fuzz
