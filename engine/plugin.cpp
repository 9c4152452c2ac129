#include "engine/plugin.hpp"

#include <dlfcn.h>

#include <exception>

namespace offdyn {

bool load_plugin(const std::string& path, Registry& reg, std::string& error) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    error = "cannot load plugin '" + path + "': " + dlerror();
    return false;
  }
  using Entry = int (*)(Registry*, int);
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "offdyn_register_plugin"));
  if (!entry) {
    error = "'" + path + "' is not an offdyn plugin (no offdyn_register_plugin function)";
    dlclose(handle);
    return false;
  }
  reg.set_origin(path);
  int rc = 0;
  try {
    rc = entry(&reg, OFFDYN_PLUGIN_ABI);
  } catch (const std::exception& e) {
    error = "plugin '" + path + "' failed to register: " + e.what();
    rc = -1;
  }
  reg.set_origin("built-in");
  if (rc != 0) {
    if (error.empty())
      error = "plugin '" + path + "' refused to register (built for another offdyn ABI version?)";
    return false;
  }
  return true;  // the library stays loaded for the life of the process
}

}  // namespace offdyn
