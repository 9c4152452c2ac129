// Robustness of a run (issue 20): an interrupted run (request_stop, or
// SIGINT / SIGTERM to the offdyn program) stops after an output sample with
// status "interrupted" and exit 130, its rows the same bytes as those of
// the run left alone; and a rerun of the same scene, case, seed and solver
// writes the same timeseries.csv byte for byte. Input that must be rejected
// before any work (exit 2), and the run's limits (--max-wall, the output
// size, the memory reported).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "engine/stages.hpp"
#include "tests/test_util.hpp"

namespace {

using namespace offdyn;

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::string tmp(const std::string& name) { return testing::TempDir() + "/robust_" + std::to_string(getpid()) + "_" + name; }

pid_t spawn_offdyn(const std::vector<std::string>& args, const std::string& log) {
  return pid_t(test::spawn_offdyn_cli(args, log));
}
int exit_code(pid_t pid) { return test::wait_exit_code(int(pid)); }

// A pendulum on rk4 with a duration it never reaches in a test.
// (1e4 s: its 1e6 rows of all channels, 0.4 GB, stay under the output limit
// that refuses a run of several GB before it starts.)
std::string endless_pendulum() {
  std::string s = test::pendulum(30, R"({ "type": "rk4", "dt": 1e-3 })", 1e4);
  s.insert(s.rfind('}'), R"(, "output": { "dt": 0.01 })");
  return s;
}

// Runs the endless pendulum, sends `sig` once timeseries.csv holds some rows,
// and checks the clean stop; returns the folder of its results.
std::string interrupt_run(int sig, const std::string& tag) {
  const std::string scene = tmp(tag + ".json"), out = tmp(tag + "_out"), log = tmp(tag + ".log");
  std::ofstream(scene) << endless_pendulum();
  const pid_t pid = spawn_offdyn({"run", scene, "--quiet", "--out", out}, log);
  EXPECT_GT(pid, 0);
  if (pid <= 0) return out;
  // Wait (polling, no fixed sleep) for the stream to hold 20 rows: the run is
  // then inside its dynamic stage. The limit only guards against a hang.
  const auto start = std::chrono::steady_clock::now();
  bool rows = false;
  while (!rows && std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    rows = lines(read(out + "/timeseries.csv")).size() > 20;
    if (!rows) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(rows) << read(log);
  kill(pid, rows ? sig : SIGKILL);
  EXPECT_EQ(exit_code(pid), 130) << read(log);
  const std::string msg = read(log);
  EXPECT_NE(msg.find("interrupted at t = "), std::string::npos) << msg;
  return out;
}

// The interrupted run's rows: well formed, and equal to the first rows of
// the run that was left alone (bytes, not to a tolerance: the same steps).
void check_prefix_of_full_run(const std::string& out, const std::string& tag) {
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  const double t_stop = summary["interrupted_at"].get<double>();
  EXPECT_GT(t_stop, 0.1);
  EXPECT_EQ(summary["stages"][0]["interrupted"], true);
  const auto rows = lines(read(out + "/timeseries.csv"));
  ASSERT_GT(rows.size(), 20u);
  EXPECT_EQ(summary["rows"].get<std::size_t>(), rows.size() - 1);
  const auto commas = [](const std::string& l) { return std::count(l.begin(), l.end(), ','); };
  for (const auto& r : rows) ASSERT_EQ(commas(r), commas(rows[0])) << r;
  // The last row is the time the summary gives, every value a number.
  std::stringstream last(rows.back());
  std::string cell;
  std::getline(last, cell, ',');
  EXPECT_DOUBLE_EQ(std::stod(cell), t_stop);
  for (; std::getline(last, cell, ',');) EXPECT_NO_THROW(std::stod(cell)) << cell;

  const std::string scene = tmp(tag + ".json"), full = tmp(tag + "_full"), log = tmp(tag + "_full.log");
  char t_end[64];
  std::snprintf(t_end, sizeof t_end, "%.17g", t_stop + 0.1);
  const pid_t pid = spawn_offdyn({"run", scene, "--quiet", "--t-end", t_end, "--out", full}, log);
  ASSERT_EQ(exit_code(pid), 0) << read(log);
  const auto ref = lines(read(full + "/timeseries.csv"));
  ASSERT_GT(ref.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i], ref[i]) << "row " << i;
}

TEST(Interrupt, SigintStopsAfterASampleAndKeepsTheRows) {
  check_prefix_of_full_run(interrupt_run(SIGINT, "int"), "int");
}

TEST(Interrupt, SigtermStopsTheSameWay) {
  const std::string out = interrupt_run(SIGTERM, "term");
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_EQ(summary["signal"], "SIGTERM");
}

// In process, for every dynamic solver: a stop requested while the 6th
// sample is written ends the stage there, through the same hook.
struct StopAt : OutputSink {
  int n = 0, at = 6;
  double t_last = -1;
  void sample(double t, const double*) override {
    t_last = t;
    if (++n == at) request_stop(SIGINT);
  }
};

TEST(Interrupt, EverySolverStopsAtTheSampleOfTheRequest) {
  for (const char* solver : {R"({ "type": "rk4", "dt": 1e-3 })", R"({ "type": "dopri5" })",
                             R"({ "type": "generalized_alpha", "dt": 1e-3 })", R"({ "type": "idas" })"}) {
    SCOPED_TRACE(solver);
    std::string text = test::pendulum(30, solver, 10);
    text.insert(text.rfind('}'), R"(, "output": { "dt": 0.01 })");
    auto model = test::compile_ok(text);
    ASSERT_TRUE(model);
    System sys(*model);
    std::vector<double> y = sys.initial_state();
    double t = 0;
    StopAt sink;
    StageOutcome last;
    const std::string msg = run_stages(*model, sys, y, t, sink, [&](const Stage&, const StageOutcome& o) { last = o; });
    EXPECT_TRUE(last.interrupted);
    EXPECT_FALSE(last.ok);
    EXPECT_EQ(sink.n, sink.at);  // no sample after the request
    EXPECT_DOUBLE_EQ(last.t_end, 0.05);  // samples at 0, 0.01, ..., 0.05
    EXPECT_EQ(msg, "interrupted at t = 0.05 s");
    EXPECT_EQ(stop_signal(), SIGINT);
    clear_stop();
  }
}

TEST(Interrupt, ARequestBeforeAStageRunsNothing) {
  auto model = test::compile_ok(test::pendulum(30, R"({ "type": "rk4", "dt": 1e-3 })", 1));
  ASSERT_TRUE(model);
  System sys(*model);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  StopAt sink;
  request_stop(SIGTERM);
  StageOutcome last;
  run_stages(*model, sys, y, t, sink, [&](const Stage&, const StageOutcome& o) { last = o; });
  clear_stop();
  EXPECT_TRUE(last.interrupted);
  EXPECT_FALSE(last.ran);
  EXPECT_EQ(sink.n, 0);
}

// Reruns: the splash-zone lift (a JONSWAP sea of 100 components whose
// phases, frequencies come from the seed; RAO vessel motion, Morison loads,
// a static stage first) twice per solver, compared byte for byte.
TEST(Determinism, RerunsWriteTheSameBytes) {
  const std::string scene = std::string(OFFDYN_SOURCE_DIR) + "/models/examples/splash_zone.json";
  for (const char* solver : {"rk4:dt=2e-3", "dopri5", "generalized_alpha:dt=5e-3", "idas"}) {
    SCOPED_TRACE(solver);
    std::string csv[2], stat[2];
    for (int k = 0; k < 2; ++k) {
      const std::string tag = std::string("det_") + solver[0] + solver[1] + std::to_string(k);
      const std::string out = tmp(tag), log = tmp(tag + ".log");
      const pid_t pid = spawn_offdyn({"run", scene, "--quiet", "--solver", solver, "--t-end", "1.5", "--out", out}, log);
      ASSERT_EQ(exit_code(pid), 0) << read(log);
      csv[k] = read(out + "/timeseries.csv");
      stat[k] = read(out + "/static.json");
    }
    EXPECT_EQ(lines(csv[0]).size(), 32u);  // header and t = 0, 0.05, ..., 1.5
    EXPECT_TRUE(csv[0] == csv[1]) << "timeseries.csv differs between reruns";
    EXPECT_TRUE(stat[0] == stat[1]) << "static.json differs between reruns";
  }
}

// Input that must be rejected before any work (exit 2), and the limits of a
// run: --max-wall, the output-size estimate, the memory used.
const char* kSpring = R"({ "bodies": [ { "name": "ground", "type": "ground" },
                 { "name": "m", "type": "point_mass", "mass": MASS, "position": [0, 0, -1] } ],
    "forces": [ { "name": "s", "type": "spring_damper", "from": [0, 0, 0], "to": "m", "stiffness": 100 } ],
    "analysis": [ { "type": "dynamic", "t_end": TEND, "solver": { "type": "rk4", "dt": 1e-4 } } ],
    "cases": { "good": {}, CASE } })";

std::string spring(const std::string& mass, const std::string& t_end, const std::string& extra_case) {
  std::string s = kSpring;
  s.replace(s.find("MASS"), 4, mass);
  s.replace(s.find("TEND"), 4, t_end);
  s.replace(s.find("CASE"), 4, extra_case);
  return s;
}

TEST(Rejected, ABrokenCaseRejectsTheWholeSceneWhicheverCaseIsRun) {
  const std::string scene = tmp("badcase.json"), out = tmp("badcase_out");
  std::ofstream(scene) << spring("1", "0.1", R"("bad": { "forces": { "s": { "stiffness": "oops" } } })");
  const auto r = test::run_offdyn_cli("run " + scene + " --case good -q --out " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("[case bad] /forces/0/stiffness"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was run"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(out + "/timeseries.csv").good()) << "a rejected scene wrote results";
}

TEST(Rejected, AbsurdMagnitudesAreTheScenesError) {
  const std::string scene = tmp("absurd.json");
  std::ofstream(scene) << spring("1e30", "0.1", R"("long": { "analysis": [ { "type": "dynamic", "t_end": 1e12 } ] })");
  const auto r = test::run_offdyn_cli("validate " + scene);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("/bodies/1/mass: absurd magnitude (found 1e+30; expected |value| <= 1e+10 kg"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[case long] /analysis/0/t_end: absurd magnitude"), std::string::npos) << r.err;
  // What real models use passes: 1e9 kg, a 1e12 N/m stiffness (the spring's 100 N/m is in the scene).
  std::ofstream(scene) << spring("1e9", "0.1", R"("stiff": { "forces": { "s": { "stiffness": 1e12 } } })");
  EXPECT_EQ(test::run_offdyn_cli("validate " + scene).code, 0);
}

TEST(Limits, MaxWallStopsTheRunAndKeepsItsResults) {
  const std::string scene = tmp("long.json"), out = tmp("long_out");
  std::ofstream(scene) << spring("1", "5000", R"("x": {})");
  const auto r = test::run_offdyn_cli("run " + scene + " --max-wall 0.3 -q --out " + out);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("wall-clock limit of 0.3 s (--max-wall) reached at t = "), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_EQ(summary["max_wall_reached"], true);
  EXPECT_GT(summary["rows"].get<long>(), 1);
  EXPECT_EQ(long(lines(read(out + "/timeseries.csv")).size()), summary["rows"].get<long>() + 1);
  EXPECT_GT(summary["peak_memory_mb"].get<double>(), 1.0);  // the process's resident set: a few MB at least
}

TEST(Limits, AHugeOutputIsRefusedBeforeAnyWorkUnlessForced) {
  const std::string scene = tmp("huge.json"), out = tmp("huge_out");
  std::ofstream(scene) << spring("1", "1e8", R"("x": {})");  // 1e10 rows of 0.01 s
  const auto r = test::run_offdyn_cli("run " + scene + " -q --out " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("would write about 2.56e+03 GB to timeseries.csv (1e+10 rows"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(out + "/timeseries.csv").good());
  // Forced, it starts (and the wall-clock limit ends it).
  const auto f = test::run_offdyn_cli("run " + scene + " -q --force --max-wall 0.2 --out " + out);
  EXPECT_EQ(f.code, 3) << f.err;
  EXPECT_NE(f.err.find("warning: the run would write"), std::string::npos) << f.err;
}

}  // namespace
