// Whole-scenario timing: a chain of N pendulum links (rigid, 1 m, spherical
// joints, the first pinned to the ground) released horizontally, simulated
// for T seconds with each solver. Prints cost per step and per body.
//   ./build/bench/bench_chain [T] [N ...]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "cli/setup.hpp"
#include "engine/integrator.hpp"
#include "engine/scene.hpp"
#include "engine/system.hpp"

using namespace offdyn;

namespace {

std::string chain(int n, const std::string& solver, double t_end) {
  std::ostringstream s;
  s << R"({ "bodies": [)";
  for (int i = 0; i < n; ++i)
    s << (i ? "," : "") << R"({ "name": "l)" << i << R"(", "type": "rigid", "mass": 1, "shape": { "box": [1, 0.05, 0.05] }, "position": [)"
      << i + 0.5 << ", 0, 0] }";
  s << R"(], "joints": [)";
  for (int i = 0; i < n; ++i)
    s << (i ? "," : "") << R"({ "name": "j)" << i << R"(", "type": "spherical", "body1": ")"
      << (i ? "l" + std::to_string(i - 1) : std::string("ground")) << R"(", "body2": "l)" << i << R"(", "at": [)" << i
      << ", 0, 0] }";
  s << R"(], "analysis": [ { "type": "dynamic", "t_end": )" << t_end << R"(, "solver": )" << solver << " } ], "
    << R"("output": { "dt": 0.1 } })";
  return s.str();
}

struct Null : OutputSink {
  void sample(double, const double*) override {}
};

}  // namespace

int main(int argc, char** argv) {
  const double T = argc > 1 ? std::atof(argv[1]) : 0.5;
  std::vector<int> sizes;
  for (int i = 2; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {10, 100, 1000};
  Registry reg;
  register_builtin_types(reg);
  // OFFDYN_BENCH_SOLVER=idas (a substring of the solver JSON) runs only the matching solvers.
  const char* only = std::getenv("OFFDYN_BENCH_SOLVER");
  const char* solvers[] = {R"({ "type": "rk4", "dt": 1e-3 })", R"({ "type": "dopri5", "rtol": 1e-6, "atol": 1e-8 })",
                           R"({ "type": "generalized_alpha", "dt": 1e-3 })", R"({ "type": "idas", "rtol": 1e-6, "atol": 1e-8 })"};
  std::printf("%-6s %-44s %10s %8s %10s %6s %12s %14s %10s\n", "links", "solver", "wall s", "steps", "rhs", "jacs",
              "us/step", "us/step/body", "max|Phi|");
  for (int n : sizes)
    for (const char* sv : solvers) {
      if (only && !std::strstr(sv, only)) continue;
      Diagnostics diag;
      auto model = compile_scene(json::parse(chain(n, sv, T)), reg, diag, ".");
      if (!model) {
        std::printf("%s", diag.format("chain", SourceMap()).c_str());
        return 2;
      }
      System sys(*model);
      auto y = sys.initial_state();
      Null sink;
      SolverStats st;
      const auto t0 = std::chrono::steady_clock::now();
      const auto res = model->stages[0].solver->integrate(sys, y, 0, T, 0.1, sink, st);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double phi = sys.constraint_residual(T, y.data()).first;
      std::printf("%-6d %-44s %10.3f %8ld %10ld %6ld %12.1f %14.3f %10.1e%s\n", n, sv, wall, st.steps,
                  st.rhs_evaluations, st.jacobians, 1e6 * wall / std::max(1L, st.steps),
                  1e6 * wall / std::max(1L, st.steps) / n, phi, res.ok ? "" : ("  FAILED: " + res.message).c_str());
      std::fflush(stdout);
    }
  return 0;
}
