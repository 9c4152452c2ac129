// `beam` (corotational finite elements) against `line` (rigid finite
// elements) on the same structure: a clamped cantilever, L = 10 m,
// EI = 1e6 N m^2, under a dead tip load P L^2/EI = 2 across it (tip turned
// 45 deg, the elastica: tip u/L = 0.16064, v/L = 0.49346, Mattiasson 1981),
// solved by the static Newton in 10 load steps from the straight start. Per
// N: the wall time of one static solve and the tip's error against the
// elastica (counter tip_error, |(u, v) - elastica| / L; the table's five
// digits resolve errors down to ~1e-5), and the cost of one right-hand side
// per element.
#include <benchmark/benchmark.h>

#include <cmath>
#include <sstream>

#include "bench/rhs_timing.hpp"
#include "cli/setup.hpp"
#include "engine/integrator.hpp"
#include "engine/model.hpp"
#include "engine/scene.hpp"
#include "engine/system.hpp"

using namespace offdyn;

namespace {

std::string cantilever(const std::string& type, int n) {
  const double l = 10.0 / n;
  std::ostringstream s;
  s.precision(17);
  s << R"({ "gravity": [0, 0, 0], "motions": { "P": { "type": "expr", "value": "-2e4 * t" } }, "assemblies": [ { "name": "b", "type": ")" << type << R"(", "elements": )" << n
    << R"(, "from": [0, 0, 0], "to": [10, 0, 0], "buoyancy": false,
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e10, "EI": 1e6 },
      "ends": { "first": { "joint": "fixed" } } } ],
    "forces": [ { "name": "P", "type": "external", "body": "b.last", "point": [)"
    << (type == "line" ? 0.5 * l : 0.0) << R"(, 0, 0], "force": [0, 0, "P"] } ],
    "analysis": [ { "type": "static", "time": 1, "load_steps": 10, "gravity_ramp": false } ] })";
  return s.str();
}

void BM_CantileverStatics(benchmark::State& state, const std::string& type) {
  const int n = int(state.range(0));
  Diagnostics diag;
  auto model = compile_scene(json::parse(cantilever(type, n)), bench::registry(), diag, ".");
  if (!model) {
    state.SkipWithError(diag.format("bench", SourceMap()).c_str());
    return;
  }
  System sys(*model);
  const Stage* stage = nullptr;
  for (const auto& st : model->stages)
    if (st.static_solver) stage = &st;
  std::vector<double> y;
  for (auto _ : state) {
    y = sys.initial_state();
    double t = 0;
    const StaticResult r = stage->static_solver->solve(sys, y, t);
    if (!r.ok) state.SkipWithError(r.message.c_str());
  }
  const BodyDef& tip = model->bodies.back();
  const double* q = y.data() + tip.state_offset;
  Vec3 x(q[0], q[1], q[2]);
  if (type == "line") x += Quat(q[3], q[4], q[5], q[6]).toRotationMatrix() * Vec3(5.0 / n, 0, 0);
  state.counters["tip_error"] = std::hypot(1 - x.x() / 10 - 0.16064, -x.z() / 10 - 0.49346);
}

void BM_CantileverRhs(benchmark::State& state, const std::string& type) {
  const int n = int(state.range(0));
  bench::time_rhs(state, cantilever(type, n), n, "s_per_element");
}

BENCHMARK_CAPTURE(BM_CantileverStatics, beam, std::string("beam"))->Arg(8)->Arg(16)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CantileverStatics, line, std::string("line"))->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CantileverRhs, beam, std::string("beam"))->Arg(100);
BENCHMARK_CAPTURE(BM_CantileverRhs, line, std::string("line"))->Arg(100);

}  // namespace

BENCHMARK_MAIN();
