// End to end through the offdyn program: exit codes, files written, partial
// results kept on failure, plugins and the --allow-plugins rule.
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/column_stats.hpp"
#include "tests/test_util.hpp"

namespace {

struct Result {
  int code;
  std::string output;
};

Result run_offdyn(const std::string& args) {
  // ctest runs tests in parallel processes: one log per process and call.
  static int calls = 0;
  const std::string log = testing::TempDir() + "/offdyn_cli_" + std::to_string(getpid()) + "_" +
                          std::to_string(++calls) + ".log";
  const int status = std::system((std::string(OFFDYN_BIN) + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string src(const std::string& rel) { return std::string(OFFDYN_SOURCE_DIR) + "/" + rel; }

}  // namespace

TEST(Cli, RunsTheShippedDemoAndWritesResults) {
  const std::string out = testing::TempDir() + "/cli_demo";
  const Result r = run_offdyn("run " + src("models/examples/snap_load.json") + " --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time,hoist.tension,load.position.z,deck.normal_force");
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_GT(summary["channels"]["hoist.tension"]["max"].get<double>(), 2e5);
  EXPECT_EQ(summary["stages"][0]["steps"], 150000);
  EXPECT_EQ(summary["stages"][0]["rhs_evaluations"], 600000);
}

TEST(Cli, OverridesAndCases) {
  const std::string out = testing::TempDir() + "/cli_case";
  Result r = run_offdyn("run " + src("models/examples/snap_load.json") + " --case adaptive --t-end 0.2 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_NE(summary["stages"][0]["solver"].get<std::string>().find("dopri5"), std::string::npos);
  EXPECT_DOUBLE_EQ(summary["stages"][0]["t_end"].get<double>(), 0.2);
  r = run_offdyn("run " + src("models/examples/snap_load.json") + " --case nope --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no case named 'nope'"), std::string::npos) << r.output;
  r = run_offdyn("run " + src("models/examples/snap_load.json") + " --solver rk5 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("did you mean 'rk4'"), std::string::npos) << r.output;
}

TEST(Cli, RunTakesSolverSettingsAsCompareDoes) {
  const std::string out = testing::TempDir() + "/cli_settings";
  const std::string scene = src("models/examples/snap_load.json");
  Result r = run_offdyn("run " + scene + " --solver dopri5:rtol=1e-5:atol=1e-7 --t-end 0.2 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_NE(summary["stages"][0]["solver"].get<std::string>().find("rtol=1e-05"), std::string::npos)
      << summary["stages"][0]["solver"];
  // A key the solver does not have is the scene's unknown-key error, with its path.
  r = run_offdyn("run " + scene + " --solver rk4:dt=1e-4:rtol=1e-3 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/analysis/0/solver/rtol: unknown key 'rtol'"), std::string::npos) << r.output;
  r = run_offdyn("run " + scene + " --solver rk4:dt --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--solver: error: bad solver setting 'dt'"), std::string::npos) << r.output;
}

TEST(Cli, RunTakesASwitchSetting) {
  // key=true/false for a boolean setting (generalized_alpha's adaptive step).
  const std::string out = testing::TempDir() + "/cli_switch";
  const std::string scene = src("models/examples/snap_load.json");
  const Result r = run_offdyn("run " + scene + " --solver generalized_alpha:adaptive=true:rtol=1e-4 --t-end 0.2 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_NE(summary["stages"][0]["solver"].get<std::string>().find("adaptive rtol=0.0001"), std::string::npos)
      << summary["stages"][0]["solver"];
}

TEST(Cli, InvalidScenesExitWithTwoAndNameTheKey) {
  const std::string bad = write("bad.json", "{ \"bodies\": [ { \"name\": \"b\", \"type\": \"point_mass\", \"mass\": -1 } ] }");
  Result r = run_offdyn("run " + bad + " --out " + testing::TempDir() + "/never");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bad.json:1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/bodies/0/mass"), std::string::npos) << r.output;
  EXPECT_EQ(run_offdyn("run " + write("empty.json", "")).code, 2);
  EXPECT_EQ(run_offdyn("run " + write("garbage.json", "\x01\x02{{{")).code, 2);
  EXPECT_EQ(run_offdyn("run /no/such/file.json").code, 2);
  EXPECT_EQ(run_offdyn("run").code, 2);
  EXPECT_EQ(run_offdyn("frobnicate").code, 2);
  EXPECT_EQ(run_offdyn("run --help").code, 0);
}

TEST(Cli, ValidateChecksEveryCase) {
  const std::string scene = write("cases.json", R"({
    "bodies": [ { "name": "b", "type": "point_mass", "mass": 1 } ],
    "cases": { "ok": { "bodies": [ { "name": "b", "type": "point_mass", "mass": 2 } ] },
               "broken": { "bodies": [ { "name": "b", "type": "point_mass", "mass": 0 } ] } } })");
  const Result r = run_offdyn("validate " + scene);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("[case broken] /bodies/0/mass"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[case ok]"), std::string::npos) << r.output;
  EXPECT_EQ(run_offdyn("validate " + src("models/examples/snap_load.json")).code, 0);
}

TEST(Cli, LinesWriteRangeResults) {
  // A 20 m hanging chain of 4 elements, static then 2 s of motion at its top:
  // ranges.csv holds the static shape, the requested time, the end and the
  // envelopes, 3 joints each, and the envelopes bracket every snapshot.
  const std::string scene = write("ranges.json", R"({
    "motions": { "m": { "type": "harmonic", "heave": [ { "amplitude": 0.2, "period": 2 } ] } },
    "bodies": [ { "name": "top", "type": "kinematic", "position": [0, 0, 30], "motion": "m" } ],
    "assemblies": [ { "name": "chain", "type": "line", "elements": 4, "from": [0, 0, 30], "to": [0, 0, 10],
      "section": { "mass_per_length": 10, "diameter": 0.05, "EA": 1e6, "EI": 1 },
      "damping": { "ratio": 0.05 }, "ends": { "first": { "joint": "spherical", "body": "top" } } } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 2, "solver": { "type": "dopri5" } } ],
    "output": { "dt": 0.1, "range_times": [1.0], "channels": ["chain.tension"] } })");
  const std::string out = testing::TempDir() + "/cli_ranges";
  const Result r = run_offdyn("run " + scene + " --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream csv(read(out + "/ranges.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "line,kind,time,arc_length,tension,bending_moment,curvature,torque,von_mises");
  std::map<std::string, std::vector<double>> tension;  // kind -> tension at the 3 joints
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 9u) << line;
    tension[cells[1]].push_back(std::stod(cells[4]));
  }
  for (const char* kind : {"static", "at", "end", "min", "max"}) EXPECT_EQ(tension[kind].size(), 3u) << kind;
  // Statically the joint at 5 m from the top carries the 15 m below it: 1471.5 N.
  EXPECT_NEAR(tension["static"][0], 15 * 10 * 9.81, 1e-3);
  for (const char* kind : {"static", "at", "end"})
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(tension["min"][k], tension[kind][k] + 1e-9) << kind;
      EXPECT_GE(tension["max"][k], tension[kind][k] - 1e-9) << kind;
    }
}

TEST(Cli, RaoCheckWritesCsvAndPng) {
  const std::string out = testing::TempDir() + "/cli_rao";
  const Result r = run_offdyn("rao " + src("models/examples/vessel_rao.json") + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.output;
  const std::string csv = read(out + "/rao_check.csv");
  EXPECT_EQ(csv.rfind("period,omega,heading_deg,surge_amplitude", 0), 0u) << csv.substr(0, 200);
  EXPECT_EQ(read(out + "/rao_check.png").substr(1, 3), "PNG");  // drawn by post/offdyn_post.py (test_post)
  // A table without conventions is refused, naming what is missing.
  const Result bad = run_offdyn("rao " + src("tests/data/rao_noconv.csv") + " --out " + out);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("do not say 'phase'"), std::string::npos) << bad.output;
  EXPECT_EQ(run_offdyn("validate " + src("models/examples/splash_zone.json")).code, 0);
}

TEST(Cli, DivergingRunExitsThreeAndKeepsPartialResults) {
  const std::string scene = write("diverge.json", R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "fast", "type": "point_mass", "mass": 1, "position": [1, 0, 0] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [0, 0, 0], "to": "fast", "stiffness": 1e8, "free_length": 0, "acts": "tension" } ],
    "analysis": [ { "type": "dynamic", "t_end": 5, "solver": { "type": "rk4", "dt": 3e-4 } } ],
    "output": { "dt": 0.0009 } })");
  const std::string out = testing::TempDir() + "/cli_diverge";
  // Without --force the step is refused before the run, naming the spring.
  const Result refused = run_offdyn("run " + scene + " --quiet --out " + out);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.output.find("stability limit"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("element 'k'"), std::string::npos) << refused.output;
  const Result r = run_offdyn("run " + scene + " --quiet --force --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("diverged at t ="), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("body 'fast'"), std::string::npos) << r.output;
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 3);
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "failed");
}

TEST(Cli, StaticStageAtALaterTimeWritesThatTime) {
  // A static stage with "time": 1 solves at t = 1 s, where the deck has
  // surged by sin(2 pi / 4) = 1 m: static.json, summary.json and the
  // equilibrium's row must all be at t = 1, the spring carrying the weight.
  const std::string scene = write("static_time.json", R"({
    "motions": { "m": { "type": "harmonic", "surge": [ { "amplitude": 1.0, "period": 4.0 } ] } },
    "bodies": [ { "name": "deck", "type": "kinematic", "motion": "m" },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [0, 0, -2] } ],
    "forces": [ { "name": "s", "type": "spring_damper", "from": "deck", "to": "p", "stiffness": 1000, "free_length": 1 } ],
    "analysis": [ { "type": "static", "time": 1.0, "load_steps": 2 } ] })");
  const std::string out = testing::TempDir() + "/cli_static_time";
  const Result r = run_offdyn("run " + scene + " --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_DOUBLE_EQ(summary["stages"][0]["t"].get<double>(), 1.0);
  const auto st = nlohmann::json::parse(read(out + "/static.json"));
  EXPECT_NEAR(st["deck.position.x"].get<double>(), 1.0, 1e-12) << st.dump();
  // The static tolerance is 1e-6 of the largest load at the start (the
  // spring's 1000 N, stretched by 1 m): 1e-3 N of residual force.
  EXPECT_NEAR(st["s.tension"].get<double>(), 9.81, 1e-3) << st.dump();
  // Sideways the mass hangs on the spring's geometric stiffness T/l ~ 9.7 N/m
  // only: the static tolerance (1e-6 N of residual force) allows 1e-7 m.
  EXPECT_NEAR(st["p.position.x"].get<double>(), 1.0, 1e-6) << st.dump();
}

TEST(Cli, EngagingAnOpenJointInADynamicStageExitsThree) {
  // A ball held by a joint that the first stage releases: it falls 0.1 m
  // (g t^2 / 2 at t = 0.1428 s) before the second stage engages the joint.
  const std::string scene = write("engage.json", R"({
    "bodies": [ { "name": "ball", "type": "point_mass", "mass": 1, "position": [0, 0, 0] } ],
    "joints": [ { "name": "hold", "type": "spherical", "body1": "ground", "body2": "ball" } ],
    "analysis": [ { "type": "dynamic", "t_end": 0.1428, "release": ["hold"], "solver": { "type": "rk4", "dt": 1e-3 } },
                  { "type": "dynamic", "t_end": 1, "engage": ["hold"], "solver": { "type": "rk4", "dt": 1e-3 } } ],
    "output": { "dt": 0.01 } })");
  const std::string out = testing::TempDir() + "/cli_engage";
  const Result r = run_offdyn("run " + scene + " --quiet --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("engages 'hold', which is open by 0.1"), std::string::npos) << r.output;  // g t^2 / 2
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 10);  // the released fall is kept
}

TEST(Cli, PluginsLoadOnlyWhenTheUserSaysSo) {
  const std::string scene = src("examples/plugin/falling_ball.json");
  const std::string out = testing::TempDir() + "/cli_plugin";
  EXPECT_EQ(run_offdyn("run " + scene + " --quiet --out " + out).code, 2);  // unknown type without the plugin
  Result r = run_offdyn("run " + scene + " --quiet --plugin " + OFFDYN_PLUGIN_SO + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  // Terminal velocity m g / c = 4.905 m/s, reached to e^{-c t / m} = 4.5e-5 after 5 s.
  const auto s = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_NEAR(s["channels"]["ball.velocity.z"]["min"].get<double>(), -4.905 * (1 - std::exp(-10.0)), 1e-6);
  EXPECT_NE(run_offdyn("list --plugin " + std::string(OFFDYN_PLUGIN_SO)).output.find("linear_drag"), std::string::npos);

  // A scene that names its plugin: refused without --allow-plugins.
  std::string text = read(scene);
  text.insert(text.find('{', text.find("\n{")) + 1, "\n  \"plugins\": [\"" + std::string(OFFDYN_PLUGIN_SO) + "\"],");
  const std::string named = write("named_plugin.json", text);
  r = run_offdyn("run " + named + " --quiet --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--allow-plugins"), std::string::npos) << r.output;
  r = run_offdyn("run " + named + " --quiet --allow-plugins --out " + out);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(run_offdyn("run " + scene + " --plugin /no/such.so").code, 2);
}

TEST(Cli, ListAndSchema) {
  const Result l = run_offdyn("list");
  EXPECT_EQ(l.code, 0);
  EXPECT_NE(l.output.find("rope:"), std::string::npos);
  const Result s = run_offdyn("schema");
  EXPECT_EQ(s.code, 0);
  EXPECT_NO_THROW(nlohmann::json::parse(s.output));
}

TEST(Cli, CompareRunsEverySolverAgainstAReference) {
  const std::string out = testing::TempDir() + "/cli_compare";
  const Result r = run_offdyn("compare " + src("models/examples/snap_load.json") +
                              " --solvers rk4:dt=1e-4,dopri5:rtol=1e-7 --channel hoist.tension --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("reference dopri5:rtol=1e-10:atol=1e-12"), std::string::npos) << r.output;
  const std::string csv = read(out + "/compare.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header, reference, two solvers
  // rk4 at 1e-4 s is within 1 N of the reference on a 210 kN peak.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line), std::getline(lines, line), std::getline(lines, line);
  EXPECT_EQ(line.rfind("rk4:dt=0.0001,1,", 0), 0u) << line;
  EXPECT_LT(std::stod(line.substr(line.rfind(',') + 1)), 1.0);
  EXPECT_EQ(run_offdyn("compare " + src("models/examples/snap_load.json") + " --solvers rk4:dt=abc").code, 2);
  // A scene with a static stage first: every solver starts from the equilibrium.
  const std::string st = write("static_then_dynamic.json", R"({
    "bodies": [ { "name": "b", "type": "point_mass", "mass": 10, "position": [0, 0, -1] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [0, 0, 0], "to": "b", "stiffness": 1000, "free_length": 1 } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 1 } ],
    "output": { "dt": 0.1, "channels": ["b.position.z"] } })");
  const Result s = run_offdyn("compare " + st + " --solvers rk4:dt=1e-3,generalized_alpha --out " + out);
  EXPECT_EQ(s.code, 0) << s.output;
  EXPECT_EQ(s.output.find("failed"), std::string::npos) << s.output;
  // --t-end 0 runs the statics only: static.json and one row at the equilibrium.
  const std::string sdir = testing::TempDir() + "/cli_statics_only";
  const Result so = run_offdyn("run " + st + " --t-end 0 --quiet --out " + sdir);
  ASSERT_EQ(so.code, 0) << so.output;
  const auto eq = nlohmann::json::parse(read(sdir + "/static.json"));
  EXPECT_NEAR(eq["b.position.z"].get<double>(), -1 - 10 * 9.81 / 1000, 1e-6);
  EXPECT_NEAR(eq["k.tension"].get<double>(), 98.1, 1e-3);
  const std::string rows = read(sdir + "/timeseries.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 2);
  const Result bad = run_offdyn("compare " + src("models/examples/snap_load.json") + " --solvers rk9");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.output.find("wrote"), std::string::npos) << bad.output;  // nothing was written
}

namespace {

// The time in "... at t = X s ..." of a message.
double time_in(const std::string& text, const std::string& after) {
  const auto at = text.find(after);
  if (at == std::string::npos) return NAN;
  const auto t = text.find("at t = ", at);
  return t == std::string::npos ? NAN : std::stod(text.substr(t + 7));
}

// The last row's time in a timeseries.csv.
double last_time(const std::string& csv) {
  const auto end = csv.find_last_not_of('\n');
  const auto start = csv.rfind('\n', end);
  return std::stod(csv.substr(start + 1));
}

}  // namespace

// issue 22: the shipped snap load hauled in past its 20 m of rope (0.5 m/s,
// L = 0 at 40 s). The rope's floor is length/1000 = 0.02 m, reached at
// t = (20 - 0.02) / 0.5 = 39.96 s: the run stops there with exit 3, naming
// the rope, and keeps what it wrote. (At dt = 1e-3 s instead of the scene's
// 1e-5 s to keep the test short: the rope's EA/L at the floor, 5e9 N/m on
// 10 t, still allows 3.9e-3 s, so the floor and not the watch stops it.)
TEST(Cli, RopeHauledInToItsFloorExitsThree) {
  const std::string out = testing::TempDir() + "/cli_rope_floor";
  const Result r =
      run_offdyn("run " + src("models/examples/snap_load.json") + " --t-end 42 --dt 1e-3 --quiet --out " + out);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("rope 'hoist' hauled in to its floor"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("min_length = 0.02 m"), std::string::npos) << r.output;
  // Found at the end of the first step with L <= 0.02 m: 39.96 s, one step of
  // slack for the round-off of 0.5 t.
  const double t_stop = time_in(r.output, "hauled in");
  EXPECT_GE(t_stop, 39.96 - 1e-9) << r.output;
  EXPECT_LE(t_stop, 39.961 + 1e-9) << r.output;
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_NEAR(last_time(csv), 39.96, 1.5e-3);  // every output before the stop is kept
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_NE(summary["error"].get<std::string>().find("hoist"), std::string::npos);
  // Nothing flew: the load stayed below the crane tip (z = 19.8 m).
  EXPECT_LT(summary["channels"]["load.position.z"]["max"].get<double>(), 19.8);
}

// The step-stability watch (engine/stability.hpp): a 10 kg load on a rope of
// EA = 1e8 N, 20 m hauled in at 1 m/s, rk4 at dt = 1e-3 s. At the start
// |lambda| = sqrt(EA/(L m)) = 707 1/s, |lambda| dt = 0.71 < 2.78; the
// bound is crossed at L = EA dt^2 / (m 2.78^2) = 1.294 m, t = 18.706 s,
// long before the floor (0.02 m). The watch looks every 100 steps (0.1 s),
// so the run stops at 18.8 s, naming the rope and the step it allows there.
TEST(Cli, StepStabilityWatchStopsAStiffeningRope) {
  const std::string scene = write("rope_watch.json", R"({ "gravity": [0, 0, -9.81],
    "motions": { "haul": { "type": "expr", "value": "-t", "rate": "-1" } },
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 10, "position": [0, 0, -20] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": [[0, 0, 0], "load"], "EA": 1e8, "length": 20,
                  "payout": "haul" } ],
    "analysis": [ { "type": "dynamic", "t_end": 20, "solver": { "type": "rk4", "dt": 1e-3 } } ],
    "output": { "dt": 0.01 } })");
  const std::string out = testing::TempDir() + "/cli_rope_watch";
  const Result r = run_offdyn("run " + scene + " --quiet --out " + out);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no longer stable: element 'hoist'"), std::string::npos) << r.output;
  const double t_stop = time_in(r.output, "stopped");
  EXPECT_GT(t_stop, 18.706) << r.output;
  EXPECT_LE(t_stop, 18.806) << r.output;
  // The step it names: 2.78 / sqrt(EA / (L m)) at L = 20 - t_stop.
  const auto at = r.output.find("allows dt <= ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double allowed = std::stod(r.output.substr(at + 13));
  EXPECT_NEAR(allowed, 2.78 / std::sqrt(1e8 / ((20 - t_stop) * 10)), 1e-3 * allowed) << r.output;  // 6 digits printed
  EXPECT_NEAR(last_time(read(out + "/timeseries.csv")), t_stop, 0.01 + 1e-9);
  EXPECT_EQ(nlohmann::json::parse(read(out + "/summary.json"))["status"], "failed");
}

// issue 22: five stored elements of 2 m (10 m of pipe behind S) paid out at
// 0.5 m/s are used up at 20 s; asking for 24 s of pay-out stops the run
// there, naming the line, the time, the stored and the demanded length.
TEST(Cli, PayingOutPastTheStoredPipeExitsThree) {
  const std::string scene = write("payout_overrun.json", R"({ "gravity": [0, 0, -10],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 5, "from": [0, 0, -10], "to": [0, 0, 0],
      "section": { "mass_per_length": 10, "diameter": 0.05, "EA": 1e6, "EI": 100 },
      "damping": { "ratio": 0.5 }, "buoyancy": false, "payout": { "stored": 5, "speed": 0.5 } } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 24, "solver": { "type": "rk4", "dt": 5e-4 } } ],
    "output": { "dt": 0.1, "channels": ["pipe.paid_out"] } })");
  const std::string out = testing::TempDir() + "/cli_payout_overrun";
  const Result r = run_offdyn("run " + scene + " --quiet --out " + out);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("line 'pipe' paid out past its stored pipe"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" m stored (5 elements of 2 m"), std::string::npos) << r.output;
  const double t_stop = time_in(r.output, "paid out past");
  EXPECT_GT(t_stop, 20.0) << r.output;
  EXPECT_LE(t_stop, 20.0 + 5e-4 + 1e-9) << r.output;  // the first step past it
  const auto at = r.output.find("paid_out = ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(r.output.substr(at + 11)), 0.5 * t_stop, 1e-4);
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_LE(summary["channels"]["pipe.paid_out"]["max"].get<double>(), 10.0);
  EXPECT_NEAR(last_time(read(out + "/timeseries.csv")), 20.0, 1e-9);
  // Every solver asks the elements after each step: generalized_alpha at 2 ms stops in its first step past 20 s.
  const Result ga = run_offdyn("run " + scene + " --solver generalized_alpha:dt=2e-3 --quiet --out " + out);
  ASSERT_EQ(ga.code, 3) << ga.output;
  EXPECT_NE(ga.output.find("stopped at t = "), std::string::npos) << ga.output;
  const double t_ga = time_in(ga.output, "paid out past");
  EXPECT_GT(t_ga, 20.0) << ga.output;
  EXPECT_LE(t_ga, 20.002 + 1e-9) << ga.output;
}

// issue 22: a misspelled --channel is an error with a suggestion, even
// when the other name matches; and each solver reports when it is done.
TEST(Cli, CompareRefusesAnUnknownChannel) {
  const std::string out = testing::TempDir() + "/cli_compare_typo";
  const Result r = run_offdyn("compare " + src("models/examples/snap_load.json") +
                              " --solvers rk4:dt=1e-4 --channel hoist.tension,hoist.tensoin --out " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--channel 'hoist.tensoin'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'hoist.tension'?"), std::string::npos) << r.output;
  const Result two = run_offdyn("compare " + src("models/examples/snap_load.json") +
                                " --solvers rk4:dt=1e-4 --channel hoist.tension --channel lod.position.z --out " + out);
  EXPECT_EQ(two.code, 2) << two.output;
  EXPECT_NE(two.output.find("did you mean 'load.position.z'?"), std::string::npos) << two.output;
  // Both spellings of a list: comma-separated, a column and a channel; not a terminal: a line per solver.
  const Result ok = run_offdyn("compare " + src("models/examples/snap_load.json") +
                               " --solvers rk4:dt=1e-4 --channel hoist.tension,load.position.z --out " + out);
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("offdyn compare: [1/2] reference dopri5:rtol=1e-10:atol=1e-12 done in "), std::string::npos)
      << ok.output;
  EXPECT_NE(ok.output.find("offdyn compare: [2/2] rk4:dt=0.0001 done in "), std::string::npos) << ok.output;
  EXPECT_EQ(ok.output.find('\r'), std::string::npos) << "no bar when stderr is not a terminal";
}

// issue 22: a negative density in a user spectrum table is an error at its
// JSON pointer, not a zero.
TEST(Cli, NegativeSpectrumTableIsAnError) {
  const std::string scene = write("negative_spectrum.json", R"({
    "environment": { "waves": { "type": "spectrum", "components": 20,
      "table": [[0.3, 0.0], [0.6, 1.5], [0.9, -0.2], [1.2, 0.0]] } },
    "bodies": [ { "name": "b", "type": "point_mass", "mass": 1, "position": [0, 0, 0] } ],
    "analysis": [ { "type": "dynamic", "t_end": 1 } ] })");
  const Result r = run_offdyn("validate " + scene);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/environment/waves/table/2/1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("negative_spectrum.json:3:"), std::string::npos) << r.output;  // the line of the table
  EXPECT_NE(r.output.find("cannot be negative"), std::string::npos) << r.output;
}

// issue 22: a column that held a non-finite sample has min, max and mean
// NaN (null in summary.json) and counts them; the mean is never taken over
// the finite samples alone.
TEST(Summary, ANonFiniteSampleMakesEveryStatisticNaN) {
  offdyn::ColumnStats s;
  for (double v : {1.0, 2.0, 6.0}) s.add(v);
  EXPECT_EQ(s.to_json()["min"], 1.0);
  EXPECT_EQ(s.to_json()["max"], 6.0);
  EXPECT_EQ(s.to_json()["mean"], 3.0);
  EXPECT_FALSE(s.to_json().contains("non_finite"));
  s.add(NAN);
  s.add(4.0);
  const auto j = nlohmann::json::parse(s.to_json().dump());  // as written to summary.json
  EXPECT_TRUE(j["mean"].is_null()) << j;
  EXPECT_TRUE(j["min"].is_null()) << j;
  EXPECT_TRUE(j["max"].is_null()) << j;
  EXPECT_EQ(j["non_finite"], 1);
  offdyn::ColumnStats inf;
  inf.add(INFINITY);
  EXPECT_TRUE(std::isnan(inf.to_json()["mean"].get<double>()));
}

// issue 12: a stage that ends doubtful is a warning on stderr and in
// summary.json; with --strict the run fails there (exit 3), results kept.
TEST(Cli, StrictFailsOnAStageWarning) {
  const std::string scene = write("cli_strict.json", R"JSON({
    "motions": { "m": { "type": "harmonic", "heave": [ { "amplitude": 0.5, "period": 10 } ] } },
    "bodies": [ { "name": "deck", "type": "kinematic", "motion": "m" },
                { "name": "box", "type": "point_mass", "mass": 100, "position": [0, 0, 0] } ],
    "forces": [ { "name": "c", "type": "contact", "body": "box", "points": [[0, 0, 0]],
                  "surface": { "body": "deck" }, "stiffness": 1e6, "damping": 1e3 } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 0.1, "solver": { "type": "rk4", "dt": 1e-4 } } ] })JSON");
  const std::string out = testing::TempDir() + "/cli_strict";
  const Result plain = run_offdyn("run " + scene + " --quiet --out " + out);
  EXPECT_EQ(plain.code, 0) << plain.output;
  EXPECT_NE(plain.output.find("warning: /analysis/1: kinematic body 'deck' moves at the start"), std::string::npos)
      << plain.output;
  const auto summary = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(summary["stages"][1]["warnings"].size(), 1u);
  const Result strict = run_offdyn("run " + scene + " --quiet --strict --out " + out);
  EXPECT_EQ(strict.code, 3) << strict.output;
  EXPECT_NE(strict.output.find("--strict"), std::string::npos) << strict.output;
  const auto failed = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_NE(read(out + "/static.json").find("box.position.z"), std::string::npos);  // the statics are kept
}
