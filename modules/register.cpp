#include "modules/register.hpp"

#include "modules/modules.hpp"
#include "modules/sea/sea.hpp"

namespace offdyn {

void register_modules(Registry& reg) {
  register_sea(reg);
  register_probe(reg);
  register_morison(reg);
  register_seabed(reg);
  register_wind(reg);
  register_rao_motion(reg);
  register_line(reg);
  register_beam(reg);
  register_surrogate(reg);
}

}  // namespace offdyn
