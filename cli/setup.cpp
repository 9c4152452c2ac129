#include "cli/setup.hpp"

#include "elements/elements.hpp"
#include "engine/motions/motions.hpp"
#include "modules/register.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {

void register_builtin_types(Registry& reg) {
  register_motions(reg);
  register_elements(reg);
  register_modules(reg);
  register_solvers(reg);
}

}  // namespace offdyn
