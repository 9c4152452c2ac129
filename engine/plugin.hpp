// Run-time loadable element modules (after MBDyn): a shared library exports
//   extern "C" int offdyn_register_plugin(offdyn::Registry* reg, int abi);
// which checks `abi` against OFFDYN_PLUGIN_ABI and registers its types
// through the same API as the built-in elements. Returns 0 on success.
#pragma once
#include <string>

#include "engine/registry.hpp"

#define OFFDYN_PLUGIN_ABI 1

namespace offdyn {

// Loads one plugin; on failure returns false and sets `error`.
bool load_plugin(const std::string& path, Registry& reg, std::string& error);

}  // namespace offdyn

#define OFFDYN_PLUGIN_ENTRY extern "C" __attribute__((visibility("default"))) int offdyn_register_plugin
