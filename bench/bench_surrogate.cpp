// Cost of the neural-network surrogate (docs/surrogate.md): one evaluation of
// an offdyn-mlp/1 network with 8 inputs, two tanh layers of 16 and 3 outputs
// (the size of a reel-lay surrogate: vessel pose, reel angle, paid-out
// length), with and without its Jacobian; and the `surrogate` element in
// f(t, y) on a chain of rigid bodies against the bare chain (bench_rhs's
// baseline), each element reading 8 inputs of its body and loading it.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "bench/rhs_timing.hpp"
#include "modules/surrogate/mlp.hpp"

using namespace offdyn;

namespace {

// A network of the given widths with seeded random weights, written to a temporary file.
std::string network_file(int inputs, std::vector<int> hidden, int outputs) {
  const std::string path = (std::filesystem::temp_directory_path() / "offdyn_bench_net.json").string();
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  nlohmann::json doc = {{"format", "offdyn-mlp/1"}};
  for (int i = 0; i < inputs; ++i) doc["inputs"].push_back("x" + std::to_string(i));
  for (int i = 0; i < outputs; ++i) doc["outputs"].push_back("y" + std::to_string(i));
  doc["input_mean"] = std::vector<double>(inputs, 0.0), doc["input_scale"] = std::vector<double>(inputs, 1.0);
  doc["output_mean"] = std::vector<double>(outputs, 0.0), doc["output_scale"] = std::vector<double>(outputs, 100.0);
  hidden.push_back(outputs);
  int width = inputs;
  for (std::size_t l = 0; l < hidden.size(); ++l) {
    nlohmann::json W = nlohmann::json::array(), b = nlohmann::json::array();
    for (int r = 0; r < hidden[l]; ++r) {
      std::vector<double> row(width);
      for (double& w : row) w = U(gen);
      W.push_back(row), b.push_back(U(gen));
    }
    doc["layers"].push_back({{"weights", W}, {"bias", b}, {"activation", l + 1 < hidden.size() ? "tanh" : "identity"}});
    width = hidden[l];
  }
  std::ofstream(path) << doc.dump();
  return path;
}

const Mlp& network() {
  static const Mlp net = [] {
    Mlp n;
    std::vector<std::string> errors;
    if (!Mlp::read(network_file(8, {16, 16}, 3), n, errors)) std::fprintf(stderr, "%s\n", errors.front().c_str());
    return n;
  }();
  return net;
}

void BM_MlpEvaluate(benchmark::State& state) {
  const Mlp& net = network();
  double x[8] = {0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.4, -0.3}, y[3];
  for (auto _ : state) {
    x[0] += 1e-9;
    net.evaluate(x, y);
    benchmark::DoNotOptimize(y);
  }
}
BENCHMARK(BM_MlpEvaluate);

void BM_MlpEvaluateWithJacobian(benchmark::State& state) {
  const Mlp& net = network();
  double x[8] = {0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.4, -0.3}, y[3], J[24];
  for (auto _ : state) {
    x[0] += 1e-9;
    net.evaluate(x, y, J);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_MlpEvaluateWithJacobian);

// N rigid bodies, each with one surrogate reading its pose (6), the time
// and a constant, pushing it with a force and a moment: or none (the baseline).
std::string chain(int n, bool with_surrogate) {
  const std::string net = network_file(8, {16, 16}, 3);
  std::ostringstream s;
  s << R"({ "gravity": [0, 0, -9.81], "bodies": [)";
  for (int i = 0; i < n; ++i)
    s << (i ? ", " : "") << R"({ "name": "b)" << i << R"(", "type": "rigid", "mass": 1, "inertia": [1, 2, 3],
      "position": [)" << i + 1 << R"(, 0, 0], "angular_velocity": [0.1, 0.2, 0.3] })";
  s << R"(], "forces": [)";
  for (int i = 0; with_surrogate && i < n; ++i) {
    const std::string b = "b" + std::to_string(i);
    s << (i ? ", " : "") << R"({ "name": "s)" << i << R"(", "type": "surrogate", "network": ")" << net << R"(",
      "inputs": [ { "body": ")" << b << R"(", "quantity": "x" }, { "body": ")" << b << R"(", "quantity": "y" },
                  { "body": ")" << b << R"(", "quantity": "z" }, { "body": ")" << b << R"(", "quantity": "roll" },
                  { "body": ")" << b << R"(", "quantity": "pitch" }, { "body": ")" << b << R"(", "quantity": "yaw" },
                  { "expr": "0.1*t" }, { "expr": "1" } ],
      "loads": [ { "output": "y0", "body": ")" << b << R"(", "load": "force", "direction": [1, 0, 0], "point": [0, 0, 1] },
                 { "output": "y1", "body": ")" << b << R"(", "load": "moment", "axis": [0, 1, 0] } ] })";
  }
  s << "] }";
  return s.str();
}

void BM_RigidBodies(benchmark::State& state) { bench::time_rhs(state, chain(100, false), 100, "s_per_item"); }
BENCHMARK(BM_RigidBodies);
void BM_SurrogateElement(benchmark::State& state) { bench::time_rhs(state, chain(100, true), 100, "s_per_item"); }
BENCHMARK(BM_SurrogateElement);

}  // namespace

BENCHMARK_MAIN();
