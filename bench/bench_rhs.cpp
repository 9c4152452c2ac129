// Cost of one right-hand-side evaluation: per rigid body, per point mass and
// per force element of each type. Each element benchmark evaluates a chain
// of N rigid bodies joined by N elements; the element's own cost is the
// difference to the bare chain (BM_RigidBodies), reported by bench/README.md.
#include <benchmark/benchmark.h>

#include <sstream>

#include "bench/rhs_timing.hpp"

using namespace offdyn;

namespace {

// N bodies on a line along x, 1 m apart; `element(i)` joins body i-1 (or ground) to body i.
std::string chain(int n, const std::string& body_type, const std::string& element,
                  const std::string& environment = "{}") {
  std::ostringstream s;
  s << R"({ "environment": )" << environment << R"(, "motions": { "pay": { "type": "expr", "value": "0.01*t" },
                         "deck": { "type": "harmonic", "heave": [ { "amplitude": 1, "period": 8 } ] } },
            "bodies": [ { "name": "deck", "type": "kinematic", "motion": "deck" })";
  for (int i = 0; i < n; ++i) {
    s << ", { \"name\": \"b" << i << "\", \"type\": \"" << body_type << "\", \"mass\": 1, ";
    if (body_type == "rigid") s << "\"inertia\": [1, 2, 3], \"angular_velocity\": [0.1, 0.2, 0.3], ";
    s << "\"position\": [" << i + 1 << ", 0, 0.01], \"velocity\": [0, 0.1, 0] }";
  }
  s << " ], \"forces\": [";
  for (int i = 0; i < n && !element.empty(); ++i) {
    std::string e = element;
    const std::string prev = i == 0 ? "deck" : "b" + std::to_string(i - 1), cur = "b" + std::to_string(i);
    for (auto [key, val] : {std::pair{"@P", prev}, std::pair{"@C", cur}, std::pair{"@I", std::to_string(i)}})
      for (std::size_t p; (p = e.find(key)) != std::string::npos;) e.replace(p, 2, val);
    s << (i ? ", " : "") << e;
  }
  s << "] }";
  return s.str();
}

void run_rhs(benchmark::State& state, const std::string& scene, int n) {
  bench::time_rhs(state, scene, n, "s_per_item");
}

const std::map<std::string, std::string>& elements() {
  static const std::map<std::string, std::string> e = {
      {"spring_damper", R"({ "name": "e@I", "type": "spring_damper", "from": "@P", "to": "@C", "stiffness": 1e5, "damping": 10 })"},
      {"rope", R"({ "name": "e@I", "type": "rope", "path": ["@P", "@C"], "EA": 1e6, "payout": "pay" })"},
      {"rope_over_sheave", R"({ "name": "e@I", "type": "rope", "path": ["@P", [0, 5, 5], "@C"], "parts": [1, 2], "EA": 1e6 })"},
      {"clearance", R"({ "name": "e@I", "type": "clearance", "from": "@P", "to": "@C", "axis": [0, 1, 0], "gap": 0.0, "stiffness": 1e5, "damping": 10 })"},
      {"bushing", R"({ "name": "e@I", "type": "bushing", "body1": "@P", "body2": "@C", "stiffness": [1, 1, 1, 1, 1, 1], "damping": [1, 1, 1, 1, 1, 1] })"},
      {"contact_4pt", R"({ "name": "e@I", "type": "contact", "body": "@C", "points": [[0.5, 0.5, -0.02], [-0.5, 0.5, -0.02], [0.5, -0.5, -0.02], [-0.5, -0.5, -0.02]], "surface": { "body": "deck" }, "stiffness": 1e6, "damping": 100, "friction": 0.3 })"},
      {"external", R"({ "name": "e@I", "type": "external", "body": "@C", "force": [1, "pay", 0], "moment": [0, 0, 1] })"},
      {"shock_absorber", R"({ "name": "e@I", "type": "shock_absorber", "from": "@P", "to": "@C", "free_length": 0.9, "S1": 1e3, "S2": 2e3, "delta1": 0.01, "delta2": 0.5 })"}};
  return e;
}

// The sea's elements, each with the environment it is measured in: still
// water, one Airy wave, and a JONSWAP sea of 100 components. Morison
// cylinders hang 12 to 20 m below their bodies (fully wet, 10 segments).
const std::map<std::string, std::pair<std::string, std::string>>& sea_elements() {
  static const std::string calm = R"({ "water": { "depth": 100 }, "current": { "speed": 1 } })";
  static const std::string airy = R"({ "water": { "depth": 100 }, "waves": { "type": "airy", "height": 2, "period": 8 } })";
  static const std::string jonswap =
      R"({ "water": { "depth": 100 }, "waves": { "type": "jonswap", "hs": 2, "tp": 8, "components": 100 } })";
  static const std::string morison =
      R"({ "name": "e@I", "type": "morison", "body": "@C", "from": [0, 0, -20], "to": [0, 0, -12], "diameter": 0.5 })";
  static const std::string morison_no_ca =
      R"({ "name": "e@I", "type": "morison", "body": "@C", "from": [0, 0, -20], "to": [0, 0, -12], "diameter": 0.5, "ca_normal": 0 })";
  static const std::map<std::string, std::pair<std::string, std::string>> e = {
      {"morison_current", {calm, morison}},
      {"morison_airy", {airy, morison}},
      {"morison_current_no_added_mass", {calm, morison_no_ca}},
      {"morison_jonswap100", {jonswap, morison}},
      {"seabed_4pt", {R"({ "water": { "depth": 0.99, "level": 1.0 }, "seabed": { "stiffness": 1e5, "friction": { "axial": 0.2, "lateral": 0.4 } } })",
                      R"({ "name": "e@I", "type": "seabed", "body": "@C", "points": [[0.5, 0, -0.02], [-0.5, 0, -0.02], [0, 0.5, -0.02], [0, -0.5, -0.02]] })"}},
      {"wind", {R"({ "wind": { "speed": 20, "exponent": 0.12 } })", R"({ "name": "e@I", "type": "wind", "body": "@C", "area": 4 })"}}};
  return e;
}

void BM_RigidBodies(benchmark::State& state) {
  const int n = int(state.range(0));
  run_rhs(state, chain(n, "rigid", ""), n);
}
void BM_PointMasses(benchmark::State& state) {
  const int n = int(state.range(0));
  run_rhs(state, chain(n, "point_mass", ""), n);
}
BENCHMARK(BM_RigidBodies)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_PointMasses)->Arg(100);

void BM_Element(benchmark::State& state, std::string type) {
  const int n = int(state.range(0));
  run_rhs(state, chain(n, "rigid", elements().at(type)), n);
}

void BM_SeaElement(benchmark::State& state, std::string type) {
  const int n = int(state.range(0));
  const auto& [env, element] = sea_elements().at(type);
  run_rhs(state, chain(n, "rigid", element, env), n);
}

const int registered = [] {
  for (const auto& [name, text] : elements())
    benchmark::RegisterBenchmark(("BM_RigidChainWith/" + name).c_str(), BM_Element, name)->Arg(100);
  for (const auto& [name, text] : sea_elements())
    benchmark::RegisterBenchmark(("BM_RigidChainWith/" + name).c_str(), BM_SeaElement, name)->Arg(100);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
