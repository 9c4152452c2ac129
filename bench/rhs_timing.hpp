// Shared by the Google Benchmark programs: the built-in registry and the
// timing of f(t, y) of a scene, reported per item (body, element) under
// `counter` (seconds per item and evaluation).
#pragma once
#include <benchmark/benchmark.h>

#include <string>

#include "engine/registry.hpp"

namespace offdyn::bench {

const Registry& registry();
void time_rhs(benchmark::State& state, const std::string& scene, int items, const char* counter);

}  // namespace offdyn::bench
