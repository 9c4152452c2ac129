#include "bench/rhs_timing.hpp"

#include "cli/setup.hpp"
#include "engine/scene.hpp"
#include "engine/system.hpp"

namespace offdyn::bench {

const Registry& registry() {
  static const Registry r = [] {
    Registry reg;
    register_builtin_types(reg);
    return reg;
  }();
  return r;
}

void time_rhs(benchmark::State& state, const std::string& scene, int items, const char* counter) {
  Diagnostics diag;
  auto model = compile_scene(json::parse(scene), registry(), diag, ".");
  if (!model) {
    state.SkipWithError(diag.format("bench", SourceMap()).c_str());
    return;
  }
  System sys(*model);
  auto y = sys.initial_state();
  std::vector<double> yd(y.size());
  double t = 0;
  for (auto _ : state) {
    sys.rhs(t, y.data(), yd.data());
    benchmark::DoNotOptimize(yd.data());
    t += 1e-6;
  }
  state.counters[counter] = benchmark::Counter(double(state.iterations()) * items,
                                               benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace offdyn::bench
