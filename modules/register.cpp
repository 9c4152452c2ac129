#include "modules/register.hpp"

namespace offdyn {

void register_modules(Registry&) {
  // The sea, vessel motion, Morison loads, buoyancy, seabed and wind register here.
}

}  // namespace offdyn
