// Cost of one right-hand-side evaluation of a line of N rigid finite
// elements (the J-lay pipe of models/jlay scaled to N elements: SDEs, a
// Morison cylinder with added mass and two seabed points per element, ball
// joints at both ends), per element, for N = 100 ... 2000: it must grow
// linearly in N. A bare line (no hydro, no seabed) separates the SDEs' share.
#include <benchmark/benchmark.h>

#include <sstream>

#include "bench/rhs_timing.hpp"

using namespace offdyn;

namespace {

std::string line(int n, bool sea) {
  std::ostringstream s;
  s << R"({ "environment": { "water": { "depth": 600 }, "seabed": { "stiffness": 1.1e5 } },
    "assemblies": [ { "name": "pipe", "type": "line", "elements": )" << n << R"(,
      "from": [0, 0, -600], "to": [700, 0, 0], "shape": "catenary", "length": 1000,
      "section": { "outer_diameter": 0.1135, "wall_thickness": 0.00595, "youngs_modulus": 2.1e11, "density": 7900 },)"
    << (sea ? R"("hydro": { "cd_normal": 1.0, "ca_normal": 1.0 }, "seabed_contact": true,)" : R"("buoyancy": false,)")
    << R"("ends": { "first": { "joint": "spherical" }, "last": { "joint": "spherical" } } } ] })";
  return s.str();
}

void BM_LineRhs(benchmark::State& state, bool sea) {
  const int n = int(state.range(0));
  bench::time_rhs(state, line(n, sea), n, "s_per_element");
}

BENCHMARK_CAPTURE(BM_LineRhs, sea, true)->Arg(100)->Arg(200)->Arg(500)->Arg(1000)->Arg(2000);
BENCHMARK_CAPTURE(BM_LineRhs, bare, false)->Arg(100)->Arg(2000);

}  // namespace

BENCHMARK_MAIN();
