// Checkpoints and resumed runs (issue 20, part 4): a run stopped (a stop
// request, like Ctrl-C) or killed (SIGKILL) and resumed from its
// checkpoint.cbor with `--resume` writes the same timeseries.csv and
// ranges.csv, byte for byte, and the same statistics in summary.json, as
// the run left alone. Bytes, not a tolerance: a resumed solver goes on with
// the same steps, controller state and iteration matrices (with the pivots
// KLU refactors them on), and the elements' history variables.
//
// The scene has what a checkpoint must carry: a static stage on a lock, two
// dynamic stages (the lock released in the first: its switch is replayed),
// a winch (history variables: its turn count), a line (ranges.csv
// envelopes and a snapshot at range_times), a revolute joint (constraint
// multipliers), the winch's rope (a kink where it goes slack, which the
// hoist never reaches here).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "engine/checkpoint.hpp"
#include "engine/runner.hpp"
#include "engine/stages.hpp"
#include "solvers/sparse_lu.hpp"
#include "tests/test_util.hpp"

namespace {

using namespace offdyn;

std::string tmp(const std::string& name) {
  return testing::TempDir() + "/ckpt_" + std::to_string(getpid()) + "_" + name;
}

std::string scene(const std::string& solver, double t_stage, double every) {
  std::ostringstream s;
  s.precision(17);
  s << R"({
    "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 20] } },
                { "name": "drum", "type": "rigid", "mass": 2000, "inertia": [300, 300, 500],
                  "position": [-5, 0, 20] },
                { "name": "load", "type": "point_mass", "mass": 5000, "position": [0, 0, 0] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["drum", "ground.tip", "load"], "EA": 2e8,
                  "damping": 2e5 },
                { "name": "w", "type": "winch", "rope": "hoist", "joint": "hinge", "radius": 0.4,
                  "torque": 30000 } ],
    "assemblies": [ { "name": "tail", "type": "line", "elements": 6, "from": [0, 0, 0], "to": [0, 0, -6],
                      "length": 6, "section": { "mass_per_length": 50, "diameter": 0.1, "EA": 1e7, "EI": 2e4 },
                      "ends": { "first": { "joint": "spherical", "body": "load" } } } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "drum", "axis": [0, 0, 1],
                  "lock": true } ],
    "analysis": [ { "type": "static" },
                  { "type": "dynamic", "t_end": )" << t_stage << R"(, "release": ["hinge.lock"], "solver": )" << solver << R"( },
                  { "type": "dynamic", "t_end": )" << t_stage << R"(, "solver": )" << solver << R"( } ],
    "output": { "dt": 0.01, "range_times": [0.35], "checkpoint_every": )" << every << R"( } })";
  return s.str();
}

// Stops the run (as Ctrl-C does) when the n-th row is written.
struct StopAtRow : RowObserver {
  long n, rows = 0;
  explicit StopAtRow(long n) : n(n) {}
  void columns(const std::vector<std::string>&) override {}
  void row(double, const double*) override {
    if (++rows == n) request_stop(SIGINT);
  }
};

int run(const Model& model, const std::string& out, bool resume, RowObserver* observer = nullptr) {
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = true;
  opt.resume = resume;
  opt.observer = observer;
  std::ostringstream log;
  opt.log = &log;
  clear_stop();
  const int code = run_model(model, opt);
  clear_stop();
  if (code != 0 && code != kExitInterrupted) ADD_FAILURE() << log.str();
  return code;
}

nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(test::read_text(dir + "/summary.json")); }

// The resumed run's files against the uninterrupted run's.
void expect_same_results(const std::string& ref, const std::string& resumed) {
  const std::string a = test::read_text(ref + "/timeseries.csv"), b = test::read_text(resumed + "/timeseries.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "timeseries.csv differs (" << a.size() << " against " << b.size() << " bytes)";
  EXPECT_TRUE(test::read_text(ref + "/ranges.csv") == test::read_text(resumed + "/ranges.csv"));
  const auto sa = summary(ref), sb = summary(resumed);
  EXPECT_EQ(sb["status"], "ok");
  EXPECT_EQ(sa["rows"], sb["rows"]);
  EXPECT_TRUE(sa["channels"] == sb["channels"]) << "summary.json's statistics differ";
  EXPECT_EQ(sa["stages"].size(), sb["stages"].size());
}

// For each solver that writes checkpoints, stops in the first and in the
// second dynamic stage, then resumes: the same bytes as the run left alone.
TEST(Checkpoint, AStoppedRunResumesToTheSameBytesWithEverySolver) {
  for (const char* solver :
       {R"({ "type": "rk4", "dt": 1e-3 })", R"({ "type": "dopri5", "rtol": 1e-7 })",
        R"({ "type": "generalized_alpha", "dt": 2e-3 })",
        R"({ "type": "generalized_alpha", "dt": 2e-3, "adaptive": true, "rtol": 1e-4 })"}) {
    SCOPED_TRACE(solver);
    auto model = test::compile_ok(scene(solver, 0.6, 0.1));
    ASSERT_TRUE(model);
    const std::string tag = std::to_string(std::hash<std::string>()(solver) % 100000);
    const std::string ref = tmp("ref" + tag);
    ASSERT_EQ(run(*model, ref, false), 0);
    EXPECT_GE(summary(ref)["checkpoints"].get<int>(), 10);
    // Row 1 is the static equilibrium, rows 2.. the first dynamic stage
    // (61 samples), then the second: a stop at row 30 and at row 100.
    for (long at : {30L, 100L}) {
      SCOPED_TRACE(at);
      const std::string out = tmp("stop" + tag + "_" + std::to_string(at));
      StopAtRow stop(at);
      ASSERT_EQ(run(*model, out, false, &stop), kExitInterrupted);
      EXPECT_EQ(summary(out)["status"], "interrupted");
      ASSERT_EQ(run(*model, out, true), 0);
      EXPECT_GT(summary(out)["resumed_from"].get<double>(), 0.2);
      expect_same_results(ref, out);
    }
  }
}

// KLU refactors a matrix on the pivots of the last full factorisation;
// SparseLU::restore rebuilds those factors from the two matrices' values,
// so a resumed generalized_alpha solves with the same bits. The first
// matrix needs a row exchange (|a00| small), the second, refactored on it,
// does not.
TEST(Checkpoint, RestoredFactorsAreTheRefactoredOnes) {
  auto matrix = [](double a00) {
    Eigen::SparseMatrix<double> A(3, 3);
    std::vector<Eigen::Triplet<double>> t = {{0, 0, a00}, {1, 0, 2.0}, {2, 0, 0.3}, {0, 1, 1.0}, {1, 1, 0.7},
                                             {2, 1, 5.0}, {0, 2, 3.0}, {1, 2, 0.1}, {2, 2, 0.9}};
    A.setFromTriplets(t.begin(), t.end());
    A.makeCompressed();
    return A;
  };
  Eigen::SparseMatrix<double> A1 = matrix(1e-3), A2 = matrix(4.0);
  SparseLU lu;
  ASSERT_TRUE(lu.factor(A1));
  ASSERT_TRUE(lu.factor(A2));
  ASSERT_TRUE(lu.refactored());
  double x[3] = {1, 2, 3};
  ASSERT_TRUE(lu.solve(x));
  SparseLU again;
  Eigen::SparseMatrix<double> B = A2;
  ASSERT_TRUE(again.restore(B, lu.pivots(), lu.refactored()));
  double z[3] = {1, 2, 3};
  ASSERT_TRUE(again.solve(z));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(x[i], z[i]) << i;  // bits, not a tolerance
  EXPECT_TRUE(std::equal(B.valuePtr(), B.valuePtr() + B.nonZeros(), A2.valuePtr()));  // A left as it was
}

// A resume refuses what does not fit: no checkpoint, another scene, a
// solver that cannot write them.
TEST(Checkpoint, ResumeRefusesAnotherSceneAndSolversWithoutCheckpoints) {
  auto model = test::compile_ok(scene(R"({ "type": "rk4", "dt": 1e-3 })", 0.3, 0.1));
  ASSERT_TRUE(model);
  const std::string out = tmp("refuse");
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = true;
  opt.resume = true;
  std::ostringstream log;
  opt.log = &log;
  EXPECT_EQ(run_model(*model, opt), 2);
  EXPECT_NE(log.str().find("no checkpoint"), std::string::npos) << log.str();
  ASSERT_EQ(run(*model, out, false), 0);
  auto other = test::compile_ok(scene(R"({ "type": "rk4", "dt": 5e-4 })", 0.3, 0.1));
  log.str("");
  EXPECT_EQ(run_model(*other, opt), 2);
  EXPECT_NE(log.str().find("another scene"), std::string::npos) << log.str();
  const std::string bad = test::compile_errors(scene(R"({ "type": "idas" })", 0.3, 0.1));
  EXPECT_NE(bad.find("/output/checkpoint_every"), std::string::npos) << bad;
  EXPECT_NE(bad.find("cannot write checkpoints"), std::string::npos) << bad;
}

// The offdyn program killed with SIGKILL mid-run, then `offdyn run ...
// --resume DIR`: the same bytes as the run left alone.
TEST(Checkpoint, AKilledRunResumesFromItsLastCheckpoint) {
  const std::string file = tmp("kill.json"), out = tmp("kill_out"), ref = tmp("kill_ref");
  // Long enough (2 x 4 s at dt = 2e-4) that the kill lands while it runs;
  // the first checkpoint comes after 0.25 s of 8.
  std::ofstream(file) << scene(R"({ "type": "rk4", "dt": 2e-4 })", 4.0, 0.25);
  const auto ok = test::run_offdyn_cli("run " + file + " --quiet --out " + ref);
  ASSERT_EQ(ok.code, 0) << ok.err;
  const int pid = test::spawn_offdyn_cli({"run", file, "--quiet", "--out", out}, tmp("kill.log"));
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (!std::ifstream(out + "/" + kCheckpointFile) && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  ASSERT_EQ(test::wait_exit_code(pid), 1000 + SIGKILL) << "the run ended before it was killed";
  EXPECT_FALSE(std::ifstream(out + "/summary.json")) << "a killed run writes no summary";
  const auto resumed = test::run_offdyn_cli("run " + file + " --quiet --resume " + out);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  expect_same_results(ref, out);
}

}  // namespace
