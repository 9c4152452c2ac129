// The neural-network surrogate (docs/surrogate.md): inference of a network
// written by hand against values worked out by hand and its Jacobian
// against central differences; the `surrogate` element driving a hinge, a
// free body and a point mass against the closed-form periods of the linear
// oscillators its hand-made networks make; the out-of-range warning; bad
// network files and training blocks (exit 2 with the JSON path); and
// `offdyn surrogate train` end to end on a spring whose tension has a
// closed form, checked at points that are not among the samples.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include <nlohmann/json.hpp>

#include "engine/scene.hpp"
#include "modules/surrogate/mlp.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

const std::string kData = std::string(OFFDYN_SOURCE_DIR) + "/tests/data/surrogate/";

Mlp read_net(const std::string& file) {
  Mlp net;
  std::vector<std::string> errors;
  EXPECT_TRUE(Mlp::read(file, net, errors)) << (errors.empty() ? "" : errors.front());
  return net;
}

// The times at which x(t) crosses zero downwards, interpolated linearly
// between output samples.
std::vector<double> down_crossings(const std::vector<double>& t, const std::vector<double>& x) {
  std::vector<double> out;
  for (std::size_t i = 1; i < x.size(); ++i)
    if (x[i - 1] > 0 && x[i] <= 0) out.push_back(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
  return out;
}

// The mean period of a channel from its downward zero crossings over a dynamic run.
double period(const std::string& scene, const std::string& channel, double dt_out) {
  auto m = test::compile_ok(scene);
  if (!m) return NAN;
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  std::vector<double> t, x;
  const auto run = test::integrate(*m, dt_out);
  EXPECT_TRUE(run.result.ok) << run.result.message;
  for (std::size_t i = 0; i < run.rec.t.size(); ++i) {
    t.push_back(run.rec.t[i]);
    x.push_back(test::channel_value(sys, channel, run.rec.t[i], run.rec.y[i])[0]);
  }
  const auto z = down_crossings(t, x);
  if (z.size() < 2) return NAN;
  return (z.back() - z.front()) / double(z.size() - 1);
}

// The interpreter offdyn runs the training script with (post/CMakeLists.txt).
bool have_sklearn() {
  return std::system((std::string(OFFDYN_PYTHON_EXE) + " -c 'import sklearn' > /dev/null 2>&1").c_str()) == 0;
}

}  // namespace

TEST(MlpInference, HandWrittenNetworkAgainstHandValues) {
  const Mlp net = read_net(kData + "hand_net.json");
  ASSERT_EQ(net.layers.size(), 3u);
  // x = (3, 6): standardised (1, 1); tanh layer (tanh 0.5, tanh 0); relu
  // layer (tanh 0.5 + 0.1, 0); identity layer (2 (tanh 0.5 + 0.1) + 1,
  // -(tanh 0.5 + 0.1)); outputs times (10, 0.5) plus (5, -1).
  const double x[2] = {3, 6};
  double y[2];
  net.evaluate(x, y);
  const double h = std::tanh(0.5) + 0.1;
  // Only rounding separates the two evaluations (a few ulps of ~26).
  EXPECT_NEAR(y[0], 10 * (2 * h + 1) + 5, 1e-13);
  EXPECT_NEAR(y[1], -0.5 * h - 1, 1e-13);
  EXPECT_NEAR(y[0], 26.242343145200195, 1e-12);  // the same, computed apart in Python
}

TEST(MlpInference, JacobianAgainstCentralDifferences) {
  // Central differences of step 1e-6 err by h^2/6 |f'''| ~ 1e-13 relative
  // plus round-off 1e-16 |f| / h ~ 1e-10 of the outputs (~1e2): 1e-7 of the
  // largest entry is a margin of 100 and far below a wrong chain-rule factor.
  for (const char* file : {"hand_net.json", "jacobian_net.json"}) {
    const Mlp net = read_net(kData + file);
    const int ni = net.input_count(), no = net.output_count();
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> U(-2, 2);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> x(ni), y(no), J(no * ni), yp(no), ym(no);
      for (double& v : x) v = U(gen);
      net.evaluate(x.data(), y.data(), J.data());
      double worst = 0, largest = 0;
      for (int k = 0; k < ni; ++k) {
        const double step = 1e-6;
        auto xp = x, xm = x;
        xp[k] += step, xm[k] -= step;
        net.evaluate(xp.data(), yp.data());
        net.evaluate(xm.data(), ym.data());
        for (int o = 0; o < no; ++o) {
          worst = std::max(worst, std::abs(J[o * ni + k] - (yp[o] - ym[o]) / (2 * step)));
          largest = std::max(largest, std::abs(J[o * ni + k]));
        }
      }
      EXPECT_GT(largest, 0);
      EXPECT_LT(worst, 1e-7 * largest) << file << " trial " << trial;
    }
  }
}

TEST(SurrogateElement, HingeTorqueNetworkGivesTheOscillatorPeriod) {
  // torque = -k theta with k = 200 N m/rad (one identity layer: exactly
  // linear) on a wheel of Iyy = 2 kg m^2: T = 2 pi sqrt(I / k). dopri5 at
  // rtol 1e-10 and crossings interpolated from 1e-3 s samples (error ~
  // (1e-3)^2 |x''| / 8 / |x'| ~ 1e-5 s per crossing, averaged over 5
  // periods): 1e-5 relative.
  const std::string scene = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "wheel", "type": "rigid", "mass": 10, "inertia": [1, 2, 1], "angular_velocity": [0, 0.5, 0] } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "wheel", "at": [0, 0, 0], "axis": [0, 1, 0] } ],
    "forces": [ { "name": "net", "type": "surrogate", "network": "tests/data/surrogate/linear_torque.json",
                  "inputs": [ { "joint": "hinge", "quantity": "angle" } ],
                  "loads": [ { "output": "torque", "joint": "hinge", "load": "torque" } ] } ],
    "analysis": [ { "type": "dynamic", "t_end": 3.3, "solver": { "type": "dopri5", "rtol": 1e-10, "atol": 1e-12 } } ] })";
  const double T = period(scene, "net.input.theta", 1e-3), exact = 2 * M_PI * std::sqrt(2.0 / 200.0);
  std::printf("hinge: period %.8f s, closed form %.8f s\n", T, exact);
  EXPECT_NEAR(T / exact, 1.0, 1e-5);
}

TEST(SurrogateElement, BodyMomentAndForceNetworksGiveTheOscillatorPeriods) {
  // A free body turned back about z by -200 yaw (a moment in world axes;
  // Izz = 3) and a point mass pulled back along x by -200 x (m = 5): periods
  // 2 pi sqrt(3/200) and 2 pi sqrt(5/200); tolerance as for the hinge.
  const char* net = R"({ "format": "offdyn-mlp/1", "inputs": ["u"], "outputs": ["f"], "input_mean": [0],
    "input_scale": [1], "output_mean": [0], "output_scale": [1],
    "layers": [ { "weights": [[-200]], "bias": [0], "activation": "identity" } ] })";
  const std::string file = testing::TempDir() + "/surrogate_linear_" + std::to_string(getpid()) + ".json";
  std::ofstream(file) << net;
  const std::string yaw = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 2, 3], "angular_velocity": [0, 0, 0.2] } ],
    "forces": [ { "name": "s", "type": "surrogate", "network": ")" + file + R"(",
                  "inputs": [ { "body": "b", "quantity": "yaw" } ],
                  "loads": [ { "output": "f", "body": "b", "load": "moment", "axis": [0, 0, 2], "frame": "world" } ] } ],
    "analysis": [ { "type": "dynamic", "t_end": 4.2, "solver": { "type": "dopri5", "rtol": 1e-10, "atol": 1e-12 } } ] })";
  const double Ty = period(yaw, "s.input.u", 1e-3), exact_y = 2 * M_PI * std::sqrt(3.0 / 200.0);
  const std::string push = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "p", "type": "point_mass", "mass": 5, "velocity": [0.1, 0, 0] } ],
    "forces": [ { "name": "s", "type": "surrogate", "network": ")" + file + R"(",
                  "inputs": [ { "body": "p", "quantity": "x" } ],
                  "loads": [ { "output": "f", "body": "p", "load": "force", "direction": [3, 0, 0] } ] } ],
    "analysis": [ { "type": "dynamic", "t_end": 5.5, "solver": { "type": "dopri5", "rtol": 1e-10, "atol": 1e-12 } } ] })";
  const double Tx = period(push, "s.input.u", 1e-3), exact_x = 2 * M_PI * std::sqrt(5.0 / 200.0);
  std::printf("yaw: period %.8f s (closed form %.8f); x: %.8f s (%.8f)\n", Ty, exact_y, Tx, exact_x);
  EXPECT_NEAR(Ty / exact_y, 1.0, 1e-5);
  EXPECT_NEAR(Tx / exact_x, 1.0, 1e-5);
  std::filesystem::remove(file);
}

TEST(SurrogateElement, TrainedPendulumNetworkGivesTheEllipticPeriod) {
  // examples/surrogate: a network trained on the lock moment m g L sin(theta)
  // of an arm (pendulum_train.json; net.json as committed, trained by
  // `offdyn surrogate train`) turns a wheel with the arm's inertia about the
  // hinge, I = 401 kg m^2, swinging to 60 degrees. The exact period of that
  // compound pendulum is 4 sqrt(I / (m g L)) K(sin 30 deg) (V2), K by the
  // arithmetic-geometric mean. The network's validation RMS is 0.064 % of
  // the moment's range; a moment error of that order moves the period by
  // about as much (measured 0.07 %). 0.5 % is 7 times that, and fails the
  // linearised pendulum (2 pi sqrt(I / (m g L)): 6.8 % short), a lost factor
  // -1 (no oscillation) or a wrong scale of the network's outputs.
  const std::string dir = std::string(OFFDYN_SOURCE_DIR) + "/examples/surrogate/";
  Diagnostics diag;
  SceneFile scene;
  ASSERT_TRUE(load_scene_file(dir + "pendulum_surrogate.json", scene, diag));
  auto model = compile_scene(scene.doc, test::registry(), diag, dir);
  ASSERT_TRUE(model) << diag.format("pendulum_surrogate.json", scene.map);
  System sys(*model);
  const auto run = test::integrate(*model, 0.005);
  ASSERT_TRUE(run.result.ok) << run.result.message;
  std::vector<double> t, x;
  double amplitude = 0;
  for (std::size_t i = 0; i < run.rec.t.size(); ++i) {
    t.push_back(run.rec.t[i]);
    x.push_back(test::channel_value(sys, "arm.input.theta", run.rec.t[i], run.rec.y[i])[0]);
    amplitude = std::max(amplitude, x.back());
  }
  const auto z = down_crossings(t, x);
  ASSERT_GE(z.size(), 3u);
  const double T = (z.back() - z.front()) / double(z.size() - 1);
  double a = 1, b = std::sqrt(1 - 0.25);  // K(k = 1/2) = pi / (2 AGM(1, sqrt(1 - k^2)))
  for (int i = 0; i < 30; ++i) std::tie(a, b) = std::make_pair((a + b) / 2, std::sqrt(a * b));
  const double exact = 4 * std::sqrt(401.0 / (100 * 9.81 * 2)) * M_PI / (2 * a);
  std::printf("trained pendulum: period %.5f s, exact %.5f s (%+.3f %%); amplitude %.5f rad (60 deg: %.5f)\n", T,
              exact, 100 * (T / exact - 1), amplitude, M_PI / 3);
  EXPECT_NEAR(T / exact, 1.0, 5e-3);
  EXPECT_NEAR(amplitude, M_PI / 3, 5e-3);  // the energy of the start speed, through the network's moment
}

TEST(SurrogateElement, TrainedPendulumNetworkHeldByAMomentInStatics) {
  // The case "held": 981 N m = m g L / 2 about the hinge holds the wheel where
  // the network's moment balances it, at sin(theta) = 1/2. The network's
  // moment errs by ~2.3 N m RMS (its validation error), which moves the
  // angle by 2.3 / (m g L cos 30 deg) = 1.4e-3 rad; 4e-3 rad is 3 times
  // that. Newton on the network's analytic Jacobian converges in a few
  // iterations (quadratically; differences of a Jacobian gone wrong do not).
  const std::string dir = std::string(OFFDYN_SOURCE_DIR) + "/examples/surrogate/";
  Diagnostics diag;
  SceneFile scene;
  ASSERT_TRUE(load_scene_file(dir + "pendulum_surrogate.json", scene, diag));
  json doc;
  ASSERT_TRUE(apply_case(scene.doc, "held", doc, diag));
  auto model = compile_scene(doc, test::registry(), diag, dir);
  ASSERT_TRUE(model) << diag.format("pendulum_surrogate.json", scene.map);
  System sys(*model);
  std::vector<double> y = sys.initial_state();
  const StaticResult r = test::solve_static(*model, sys, y);
  ASSERT_TRUE(r.ok) << r.message;
  const double theta = test::channel_value(sys, "arm.input.theta", 0, y)[0];
  std::printf("held: theta %.6f rad (asin 1/2 = %.6f) in %d Newton iterations\n", theta, M_PI / 6, r.iterations);
  EXPECT_NEAR(theta, M_PI / 6, 4e-3);
  EXPECT_LE(r.iterations, 8);
}

TEST(SurrogateElement, AJointTurningTooFarInOneStepStopsTheRun) {
  // 50 rad/s with rk4 steps of 0.1 s (the output interval too, else it
  // would cut the steps): ~3.4 rad in the first step, more than 0.75 pi,
  // which the angle's count over turns cannot tell from a turn the other way.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "wheel", "type": "rigid", "mass": 10, "inertia": [1, 2, 1], "angular_velocity": [0, 50, 0] } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "wheel", "at": [0, 0, 0], "axis": [0, 1, 0] } ],
    "forces": [ { "name": "net", "type": "surrogate", "network": "tests/data/surrogate/linear_torque.json",
                  "inputs": [ { "joint": "hinge", "quantity": "angle" } ], "margin": 1e9,
                  "loads": [ { "output": "torque", "joint": "hinge", "load": "torque" } ] } ],
    "analysis": [ { "type": "dynamic", "t_end": 1, "solver": { "type": "rk4", "dt": 0.1 } } ],
    "output": { "dt": 0.1 } })");
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  const std::string why = test::run_stages(*m, sys, y, t);
  EXPECT_NE(why.find("surrogate 'net': the joint of input 'theta' turned about"), std::string::npos) << "[" << why << "]";
}

TEST(SurrogateElement, OutOfTrainingRangeWarnsOnceInTheSummary) {
  const std::string dir = testing::TempDir() + "/surrogate_range_" + std::to_string(getpid());
  // Inside the range (amplitude 0.05 rad of [-0.5, 0.5]): no warning.
  auto ok = test::run_offdyn_cli("run " + kData + "oscillator.json -q --out " + dir + "/in");
  ASSERT_EQ(ok.code, 0) << ok.err;
  auto sum = nlohmann::json::parse(test::read_text(dir + "/in/summary.json"));
  EXPECT_TRUE(sum["stages"][0]["warnings"].empty()) << sum["stages"][0]["warnings"].dump();
  // Amplitude 1 rad: 50 % of the range beyond it, once, in summary.json and on stderr.
  auto fast = test::run_offdyn_cli("run " + kData + "oscillator.json --case fast -q --out " + dir + "/out");
  ASSERT_EQ(fast.code, 0) << fast.err;
  sum = nlohmann::json::parse(test::read_text(dir + "/out/summary.json"));
  const auto& w = sum["stages"][0]["warnings"];
  ASSERT_EQ(w.size(), 1u) << w.dump();
  EXPECT_NE(w[0].get<std::string>().find("input 'theta'"), std::string::npos) << w[0];
  EXPECT_NE(w[0].get<std::string>().find("outside its training range [-0.5, 0.5]"), std::string::npos) << w[0];
  EXPECT_NE(fast.err.find("warning"), std::string::npos);
  // --strict makes it a failure (exit 3).
  EXPECT_EQ(test::run_offdyn_cli("run " + kData + "oscillator.json --case fast -q --strict --out " + dir + "/s").code, 3);
  std::filesystem::remove_all(dir);
}

TEST(SurrogateElement, BadNetworkFilesAndSourcesAreReportedWithTheirPaths) {
  const std::string dir = testing::TempDir() + "/surrogate_bad_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  auto doc = nlohmann::json::parse(test::read_text(kData + "hand_net.json"));
  doc["layers"][1]["bias"] = {0.1};
  doc["layers"][2]["activation"] = "sigmoid";
  std::ofstream(dir + "/bad.json") << doc.dump();
  auto scene = [&](const std::string& net, const std::string& inputs) {
    return R"({ "bodies": [ { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] } ],
      "forces": [ { "name": "s", "type": "surrogate", "network": ")" + net + R"(", "inputs": )" + inputs + R"(,
                    "loads": [ { "output": "p", "body": "b", "load": "force", "direction": [1, 0, 0] } ] } ] })";
  };
  const std::string two = R"([ { "body": "b", "quantity": "x" }, { "expr": "0.2*t" } ])";
  std::string e = test::compile_errors(scene(dir + "/bad.json", two));
  EXPECT_NE(e.find("/forces/0/network"), std::string::npos) << e;
  EXPECT_NE(e.find("/layers/1/bias: wrong length"), std::string::npos) << e;
  EXPECT_NE(e.find("/layers/2/activation: unknown activation"), std::string::npos) << e;
  e = test::compile_errors(scene(kData + "hand_net.json", R"([ { "body": "b", "quantity": "x" } ])"));
  EXPECT_NE(e.find("/forces/0/inputs: one source per network input"), std::string::npos) << e;
  e = test::compile_errors(scene(kData + "hand_net.json", R"([ { "body": "b", "quantity": "x", "name": "b" }, { "expr": "t" } ])"));
  EXPECT_NE(e.find("/forces/0/inputs/0/name"), std::string::npos) << e;
  // The CLI: exit 2, the file, line and column of the key.
  std::ofstream(dir + "/scene.json") << scene("bad.json", two);
  const auto v = test::run_offdyn_cli("validate " + dir + "/scene.json");
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.err.find("scene.json:2:66: error: /forces/0/network: the network file"), std::string::npos) << v.err;
  std::filesystem::remove_all(dir);
}

TEST(SurrogateTraining, BadBlockExitsTwoWithThePaths) {
  const auto r = test::run_offdyn_cli("surrogate train " + kData + "spring_train.json --case bad-block --out " +
                                      testing::TempDir() + "/surrogate_badblock/net.json");
  EXPECT_EQ(r.code, 2);
  for (const char* p : {"/surrogate_training/inputs/0/parameter: the scene has no such parameter (found \"p_x\"; expected \"px\")",
                        "/surrogate_training/inputs/1/max: the sampled range is empty",
                        "/surrogate_training/outputs/0/channel: the static result has no such column"})
    EXPECT_NE(r.err.find(p), std::string::npos) << p << "\n" << r.err;
  EXPECT_NE(r.err.find("spring_train.json:19:"), std::string::npos) << r.err;
}

TEST(SurrogateTraining, FailedSamplesAreSkippedUpToTenPercent) {
  // A negative stiffness does not compile: of 20 Latin-hypercube samples of
  // k in [-50, 950] exactly one falls below 0 (one stratum of 50), of k in
  // [-200, 800] exactly four. 1 of 20 is skipped and said; 4 of 20 (20 %) fail the command.
  const std::string dir = testing::TempDir() + "/surrogate_fail_" + std::to_string(getpid());
  const auto many = test::run_offdyn_cli("surrogate train " + kData + "spring_train.json --case many-fail -q --out " +
                                         dir + "/many/net.json");
  EXPECT_EQ(many.code, 3) << many.err;
  EXPECT_NE(many.err.find("4 of 20 samples failed (more than 10 %)"), std::string::npos) << many.err;
  EXPECT_NE(many.err.find("/forces/0/stiffness: value out of range"), std::string::npos) << many.err;
  EXPECT_EQ(test::read_csv(dir + "/many/samples.csv").col.at("k").size(), 16u);  // what converged is kept
  if (!have_sklearn()) GTEST_SKIP() << "python3-sklearn is not installed (scripts/install-deps.sh installs it)";
  const auto one = test::run_offdyn_cli("surrogate train " + kData + "spring_train.json --case one-fails -q --out " +
                                        dir + "/one/net.json");
  EXPECT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("19 of 20 static samples converged"), std::string::npos) << one.out;
  EXPECT_NE(one.err.find("skipped sample"), std::string::npos) << one.err;
  EXPECT_EQ(read_net(dir + "/one/net.json").training["samples_failed"], 1);
  std::filesystem::remove_all(dir);
}

TEST(SurrogateTraining, SamplesLatinHypercubeAndTrainsTheSpringTension) {
  if (!have_sklearn()) GTEST_SKIP() << "python3-sklearn is not installed (scripts/install-deps.sh installs it)";
  const std::string dir = testing::TempDir() + "/surrogate_train_" + std::to_string(getpid());
  const auto r = test::run_offdyn_cli("surrogate train " + kData + "spring_train.json -q --out " + dir + "/net.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("validation RMS"), std::string::npos) << r.out;
  // The samples: 40 rows, one in each of the 40 strata of each input (Latin hypercube).
  const auto t = test::read_csv(dir + "/samples.csv");
  ASSERT_EQ(t.col.at("x").size(), 40u);
  for (const char* in : {"x", "z"}) {
    const double lo = std::string(in) == "x" ? 2 : 3;
    std::vector<int> strata(40, 0);
    for (double v : t.col.at(in)) ++strata[std::min(39, int((v - lo) / 2.0 * 40))];
    for (int s : strata) EXPECT_EQ(s, 1) << in;
  }
  const Mlp net = read_net(dir + "/net.json");
  ASSERT_EQ(net.input_count(), 2);
  EXPECT_EQ(net.input_min[0], 2);
  EXPECT_EQ(net.input_max[1], 5);
  EXPECT_TRUE(net.training.contains("validation_rms"));
  // At the 7 x 7 points of a grid inside the box (not samples: those are
  // random within their strata) against k (sqrt(x^2 + z^2) - L0). The
  // tension spans 2.8 kN over the box and is curved: the best plane through
  // it errs by up to 91 N at these points. A tanh net of 8 units fits 32
  // samples of so smooth a function to ~2 N RMS (its validation RMS,
  // printed; 0.08 % of the span). 20 N (0.7 % of the span) is 10 times that,
  // so that the test does not hang on the optimiser's last digits, and fails
  // a network that misses the curvature (the plane) or has a scaling wrong.
  double worst = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) {
      const double x[2] = {2.2 + 1.6 * i / 6, 3.2 + 1.6 * j / 6};
      double y;
      net.evaluate(x, &y);
      worst = std::max(worst, std::abs(y - 1000 * (std::hypot(x[0], x[1]) - 4)));
    }
  std::printf("trained spring: worst error %.3f N at 49 grid points; validation RMS %.5f N\n", worst,
              net.training["validation_rms"]["tension"].get<double>());
  EXPECT_LT(worst, 20.0);
  std::filesystem::remove_all(dir);
}

// An input `scale * angle + plus(t)`: a wheel spun at 2 rad/s about its
// hinge (no torque: the linear network's output is not a load here) over
// 4 s, more than one turn, reads 2.5 * 2 t + (0.3 - 0.1 t) at every output
// time: the angle counted over turns is the joint's, not the scaled value
// (which an earlier version committed as the angle, drifting by plus(t)
// each step). Tolerance: rk4's error on a free rotation is round-off.
TEST(SurrogateElement, ScaledAndShiftedAngleInputFollowsTheJoint) {
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "wheel", "type": "rigid", "mass": 10, "inertia": [1, 2, 1], "angular_velocity": [0, 2, 0] } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "wheel", "at": [0, 0, 0], "axis": [0, 1, 0] } ],
    "forces": [ { "name": "net", "type": "surrogate", "network": "tests/data/surrogate/linear_torque.json", "margin": 1e9,
                  "inputs": [ { "joint": "hinge", "quantity": "angle", "scale": 2.5, "plus": "0.3 - 0.1*t" } ], "loads": [] } ],
    "analysis": [ { "type": "dynamic", "t_end": 4, "solver": { "type": "rk4", "dt": 0.01 } } ] })");
  ASSERT_TRUE(m);
  const test::RunOutcome r = test::integrate(*m, 0.5);
  ASSERT_TRUE(r.result.ok) << r.result.message;
  System sys(*m);
  // channel_value at a recorded state reads no committed history: re-run the stages to the end instead.
  std::vector<double> y = sys.initial_state();
  double t = 0;
  ASSERT_EQ(test::run_stages(*m, sys, y, t), "");
  const auto x = test::channel_value(sys, "net.input.theta", t, y);
  ASSERT_EQ(x.size(), 1u);
  EXPECT_NEAR(x[0], 2.5 * 2 * 4 + 0.3 - 0.1 * 4, 1e-9);
}
