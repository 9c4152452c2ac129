// Studies (issue 19): `offdyn sweep` and `offdyn limits` on tiny scenes.
// - The grid: ranges and lists, keys as parameters, JSON pointers and
//   dotted keys, every bad input an exit-2 error before any case runs.
// - A case's results are the bytes a single `offdyn run` of the same scene
//   writes (determinism), a rerun skips finished cases, a failing case is
//   a row of the table, a Ctrl-C keeps what finished.
// - The MPI dispatcher gives the local pool's table (when MPI is built).
// - limits: the largest mass a spring can carry, dropped from rest at its
//   free length, under a tension limit X: the peak tension of the undamped
//   oscillator is 2 m g, so m* = X / (2 g) (an independent closed form).
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "study/grid.hpp"
#include "tests/test_util.hpp"

namespace {

using namespace offdyn;
using nlohmann::json;
namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return testing::TempDir() + "/sweep_" + std::to_string(getpid()) + "_" + name;
}

// A point mass hanging from a spring, released at rest at the spring's free
// length; a case "soft" halves the stiffness. T: the duration.
std::string spring_scene(const std::string& extra = "") {
  return R"({ "parameters": { "m": 10, "k": 1000, "g": 9.81, "T": 1 },
    "gravity": [0, 0, "=-g"],
    "bodies": [ { "name": "p", "type": "point_mass", "mass": "=m", "position": [0, 0, -1] } ],
    "forces": [ { "name": "s", "type": "spring_damper", "from": [0, 0, 0], "to": "p", "stiffness": "=k", "free_length": 1 } ],
    "analysis": [ { "type": "dynamic", "t_end": "=T", "solver": { "type": "rk4", "dt": 1e-3 } } ],
    "output": { "dt": 0.001, "channels": ["s.tension", "p.position"] },
    "cases": { "soft": { "parameters": { "k": 500 } }, "stiff": { "parameters": { "k": 2000 } } })" +
         extra + " }";
}

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path = tmp(name + ".json");
  std::ofstream(path) << text;
  return path;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      else if (ch == ',' && !quoted) cells.push_back(cell), cell.clear();
      else cell += ch;
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::string column(const std::vector<std::vector<std::string>>& t, std::size_t row, const std::string& name) {
  for (std::size_t j = 0; j < t[0].size(); ++j)
    if (t[0][j] == name) return t[row][j];
  ADD_FAILURE() << "no column " << name;
  return "";
}

// The table without its wall times (the one column that depends on the machine's load).
std::string table_without_wall(const std::string& path) {
  auto t = read_csv(path);
  std::size_t w = 0;
  while (w < t[0].size() && t[0][w] != "wall_s") ++w;
  std::string s;
  for (auto& r : t) {
    if (w < r.size()) r.erase(r.begin() + long(w));
    for (const auto& c : r) s += c + "|";
    s += "\n";
  }
  return s;
}

std::vector<json> values_of(const std::string& arg) {
  std::vector<study::Axis> axes;
  std::vector<std::string> errors;
  study::parse_grid_arg(arg, axes, errors);
  EXPECT_TRUE(errors.empty()) << (errors.empty() ? "" : errors[0]);
  return axes.empty() ? std::vector<json>{} : axes[0].values;
}

std::string grid_error(const std::string& arg) {
  std::vector<study::Axis> axes;
  std::vector<std::string> errors;
  study::parse_grid_arg(arg, axes, errors);
  return errors.empty() ? "" : errors[0];
}

TEST(SweepGrid, RangesIncludeBothEndsAndListsKeepTheirOrder) {
  const auto r = values_of("hs=0.5:2:0.5");
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0], 0.5);
  EXPECT_EQ(r[3], 2);  // integral: a JSON integer, as an integer key (a seed) needs
  EXPECT_TRUE(r[3].is_number_integer());
  // 0:1:0.1 has 11 values despite rounding, each as its label shows it
  const auto t = values_of("x=0:1:0.1");
  ASSERT_EQ(t.size(), 11u);
  EXPECT_EQ(t[3].get<double>(), 0.3);
  EXPECT_EQ(values_of("seed=1:10:1").size(), 10u);
  const auto l = values_of("k=3,1,2,abc");
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0], 3);
  EXPECT_EQ(l[3], "abc");
  // several axes in one --grid: an item with '=' starts the next one
  std::vector<study::Axis> axes;
  std::vector<std::string> errors;
  study::parse_grid_arg("tp=6:14:2,heading=0:180:30", axes, errors);
  ASSERT_EQ(axes.size(), 2u);
  EXPECT_EQ(axes[0].values.size(), 5u);
  EXPECT_EQ(axes[1].values.size(), 7u);
  EXPECT_NE(grid_error("hs="), "");
  EXPECT_NE(grid_error("hs=3:1:1").find("empty"), std::string::npos);
  EXPECT_NE(grid_error("hs=1:2:0").find("empty"), std::string::npos);
  EXPECT_NE(grid_error("hs=1:x"), "");
}

TEST(SweepGrid, KeysAreParametersPointersOrDottedKeys) {
  SceneFile scene;
  Diagnostics diag;
  const std::string path = write_scene("keys", spring_scene(R"(, "environment": { "waves": { "type": "none" } })"));
  ASSERT_TRUE(load_scene_file(path, scene, diag));
  std::vector<study::Axis> axes;
  std::vector<std::string> errors;
  for (const char* g : {"m=1,2", "/forces/0/stiffness=5", "waves.seed=1:2:1", "s.free_length=1"})
    study::parse_grid_arg(g, axes, errors);
  study::resolve_axes(scene, {}, axes, errors);
  ASSERT_TRUE(errors.empty()) << errors[0];
  EXPECT_TRUE(axes[0].parameter);
  EXPECT_EQ(axes[1].path, (std::vector<std::string>{"forces", "s", "stiffness"}));  // an item by its name
  EXPECT_EQ(axes[2].path, (std::vector<std::string>{"environment", "waves", "seed"}));  // not written: its default
  EXPECT_EQ(axes[3].path, (std::vector<std::string>{"forces", "s", "free_length"}));
  // The patch of a case: the named case's, then the axes'
  errors.clear();
  const json patch = study::compose_patch(scene, "soft", axes, {2, 5, 3, 1.5}, errors);
  EXPECT_EQ(patch["parameters"]["k"], 500);
  EXPECT_EQ(patch["parameters"]["m"], 2);
  EXPECT_EQ(patch["forces"]["s"]["stiffness"], 5);
  EXPECT_EQ(patch["environment"]["waves"]["seed"], 3);
  // keys that do not exist, with suggestions
  auto why = [&](const std::string& g) {
    std::vector<study::Axis> a;
    std::vector<std::string> e;
    study::parse_grid_arg(g, a, e);
    study::resolve_axes(scene, {}, a, e);
    return e.empty() ? std::string() : e[0];
  };
  EXPECT_NE(why("mm=1").find("did you mean 'm'"), std::string::npos) << why("mm=1");
  EXPECT_NE(why("/forces/sx/stiffness=1").find("did you mean 's'"), std::string::npos);
  EXPECT_NE(why("/enviroment/waves/seed=1").find("did you mean 'environment'"), std::string::npos);
  EXPECT_NE(why("wave.seed=1").find("no key"), std::string::npos);
}

TEST(Sweep, CasesAreTheBytesOfSingleRunsAndATableRowEach) {
  const std::string scene = write_scene("det", spring_scene()), out = tmp("det_out");
  const auto r = test::run_offdyn_cli("sweep " + scene + " --grid m=5,10 --grid k=1000:2000:1000 --cases soft -j 2 "
                                      "--quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = read_csv(out + "/sweep.csv");
  ASSERT_EQ(t.size(), 5u);  // header + 2 x 2 (the grid's k overrides the case's)
  EXPECT_EQ(t[1][0], "soft,m=5,k=1000");
  EXPECT_EQ(column(t, 4, "case"), "soft,m=10,k=2000");
  EXPECT_EQ(column(t, 4, "status"), "ok");
  // The peak tension of the undamped drop is 2 m g (sampled every 1 ms:
  // below it by at most m g (1 - cos(w 0.5 ms)) < 1e-4 relative).
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double m = std::stod(column(t, i, "m"));
    EXPECT_NEAR(std::stod(column(t, i, "s.tension.max")), 2 * m * 9.81, 2 * m * 9.81 * 1e-4);
  }
  // A single run of the scene with m = 10, k = 2000 written in it: the same bytes.
  std::string single = spring_scene();
  const std::string base_values = "\"m\": 10, \"k\": 1000";
  single.replace(single.find(base_values), base_values.size(), "\"m\": 10, \"k\": 2000");
  const std::string one = write_scene("det_single", single);
  const auto s = test::run_offdyn_cli("run " + one + " --quiet --out " + out + "_single");
  ASSERT_EQ(s.code, 0) << s.err;
  const std::string a = test::read_text(out + "/soft,m=10,k=2000/timeseries.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, test::read_text(out + "_single/timeseries.csv"));
  // The table's extremes are the summary's doubles, written to round-trip.
  const json sum = json::parse(test::read_text(out + "_single/summary.json"));
  EXPECT_EQ(std::stod(column(t, 4, "s.tension.max")), sum["channels"]["s.tension"]["max"].get<double>());

  // Resumable: a rerun skips every finished case and rewrites the same table.
  const std::string before = table_without_wall(out + "/sweep.csv");
  const auto again = test::run_offdyn_cli("sweep " + scene + " --grid m=5,10 --grid k=1000:2000:1000 --cases soft "
                                          "--out " + out);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("4 of 4 cases finished before: skipped"), std::string::npos) << again.err;
  EXPECT_EQ(table_without_wall(out + "/sweep.csv"), before);
}

TEST(Sweep, AFailingCaseIsARowAndTheOthersRun) {
  // g = 1e12: the mass falls beyond the divergence limit at once (exit 3).
  const std::string scene = write_scene("fail", spring_scene()), out = tmp("fail_out");
  const auto r = test::run_offdyn_cli("sweep " + scene + " --grid g=9.81,1e12,5 --channels s.tension -j 2 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = read_csv(out + "/sweep.csv");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(column(t, 1, "status"), "ok");
  EXPECT_EQ(column(t, 2, "status"), "failed");
  EXPECT_EQ(column(t, 2, "exit_code"), "3");
  EXPECT_NE(column(t, 2, "message").find("diverg"), std::string::npos) << column(t, 2, "message");
  EXPECT_EQ(column(t, 3, "status"), "ok");
  EXPECT_EQ(t[0].size(), 8u);  // case, g, status, exit_code, wall_s, s.tension min and max, message
  // Non-tty progress: a line per case.
  EXPECT_NE(r.err.find("case 3/3"), std::string::npos) << r.err;
}

TEST(Sweep, BadInputIsAnErrorBeforeAnyCaseRuns) {
  const std::string scene = write_scene("bad", spring_scene()), out = tmp("bad_out");
  auto refused = [&](const std::string& args, const std::string& says) {
    const auto r = test::run_offdyn_cli("sweep " + scene + " " + args + " --out " + out);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  refused("--grid mass=1,2", "no parameter 'mass'");
  refused("--grid mas=1,2", "did you mean 'm'");
  refused("--grid m=", "empty list");
  refused("--grid m=3:1:1", "empty");
  refused("--grid m=1,2 --cases sofft", "did you mean 'soft'");
  refused("--grid m=1,2 --channels s.tensoin", "did you mean 's.tension'");
  refused("--grid m=1,-2", "m=-2");  // the second case does not compile: labelled, nothing run
  refused("", "nothing to sweep");
}

TEST(Sweep, SeedsOfAnIrregularSeaGiveDifferentSeas) {
  const std::string scene = write_scene("seeds", spring_scene(R"(, "environment": { "water": { "depth": 100 },
      "waves": { "type": "jonswap", "hs": 2, "tp": 8, "components": 20 } },
      "probes": [ { "name": "wp", "at": [0, 0, 0] } ])"));
  std::string text = test::read_text(scene);
  text.replace(text.find("\"channels\": [\"s.tension\", \"p.position\"]"), 40, "\"channels\": [\"wp.elevation\"]    ");
  std::ofstream(scene) << text;
  const std::string out = tmp("seeds_out");
  const auto r = test::run_offdyn_cli("sweep " + scene + " --grid waves.seed=1:3:1 --grid T=4 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = read_csv(out + "/sweep.csv");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0][1], "waves.seed");
  std::set<std::string> maxima;
  for (std::size_t i = 1; i < 4; ++i) maxima.insert(column(t, i, "wp.elevation.max"));
  EXPECT_EQ(maxima.size(), 3u);  // three seeds, three seas
  // seed 2 is the sea of a scene that writes seed 2
  std::string single = text;
  single.replace(single.find("\"components\": 20"), 16, "\"components\": 20, \"seed\": 2");
  single.replace(single.find("\"T\": 1"), 6, "\"T\": 4");
  const auto s = test::run_offdyn_cli("run " + write_scene("seeds_single", single) + " --quiet --out " + out + "_single");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(test::read_text(out + "/waves.seed=2,T=4/timeseries.csv"), test::read_text(out + "_single/timeseries.csv"));
}

TEST(Sweep, InterruptKeepsFinishedCasesAndARerunSkipsThem) {
  // T = 1e4 s (1e7 steps) does not end in a test; T = 0.2 s ends at once.
  const std::string scene = write_scene("int", spring_scene()), out = tmp("int_out"), log = tmp("int.log");
  const pid_t pid = test::spawn_offdyn_cli({"sweep", scene, "--grid", "T=0.2,1e4", "-j", "2", "--out", out}, log);
  ASSERT_GT(pid, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while (!(fs::exists(out + "/T=0.2/result.json") && fs::exists(out + "/T=10000/timeseries.csv")) &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);  // to the sweep alone: it passes the stop on to the running case
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << test::read_text(log);
  const auto t = read_csv(out + "/sweep.csv");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(column(t, 1, "status"), "ok");
  EXPECT_EQ(column(t, 2, "status"), "interrupted");
  const json s = json::parse(test::read_text(out + "/T=10000/summary.json"));
  EXPECT_EQ(s["status"], "interrupted");
  // The finished case is not run again.
  const auto r = test::run_offdyn_cli("sweep " + scene + " --grid T=0.2 --out " + out);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.err.find("1 of 1 cases finished before"), std::string::npos) << r.err;
}

#ifdef OFFDYN_MPIEXEC
TEST(SweepMpi, FourRanksGiveTheLocalPoolsTable) {
  const std::string scene = write_scene("mpi", spring_scene()), out = tmp("mpi_out");
  const std::string grid = " --grid m=5:20:5 --grid k=1000,2000 --cases soft,stiff --quiet ";
  const auto local = test::run_offdyn_cli("sweep " + scene + grid + "-j 2 --out " + out + "_local");
  ASSERT_EQ(local.code, 0) << local.err;
  // Running as root (a container, CI) needs OpenMPI's explicit consent.
  const std::string env = geteuid() == 0 ? "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " : "";
  for (const std::string mode : {"shared", "gather"}) {
    const std::string cmd = env + OFFDYN_MPIEXEC + std::string(" --oversubscribe -n 4 ") + OFFDYN_BIN + " sweep " +
                            scene + grid + (mode == "gather" ? "--gather " : "") + "--out " + out + "_" + mode +
                            " > " + out + "_" + mode + ".log 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_EQ(WEXITSTATUS(rc), 0) << test::read_text(out + "_" + mode + ".log");
    EXPECT_EQ(table_without_wall(out + "_" + mode + "/sweep.csv"), table_without_wall(out + "_local/sweep.csv"))
        << mode;
    EXPECT_EQ(test::read_text(out + "_" + mode + "/stiff,m=15,k=2000/timeseries.csv"),
              test::read_text(out + "_local/stiff,m=15,k=2000/timeseries.csv"));
  }
}
#endif

TEST(Limits, TheLargestMassASpringCarriesUnderATensionLimit) {
  const std::string scene = write_scene("lim", spring_scene()), out = tmp("lim_out");
  const double X = 500, tol = 0.1;
  const auto r = test::run_offdyn_cli("limits " + scene + " --channel s.tension --max 500 --over m=1:50 --tol 0.1 "
                                      "--grid k=1000 --grid g=9.81,7 -j 2 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = read_csv(out + "/limits.csv");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0][0], "k");
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double g = std::stod(column(t, i, "g")), m_star = X / (2 * g);
    const double limit = std::stod(column(t, i, "m_limit")), exceeds = std::stod(column(t, i, "m_exceeds"));
    EXPECT_EQ(column(t, i, "status"), "ok");
    // The bisection brackets m*: the passing value within tol below it, the
    // failing one above it (the sampled peak is below 2 m g by < 1e-4
    // relative, so the bracket may sit that much above m*).
    EXPECT_LE(limit, m_star * (1 + 1e-4)) << i;
    EXPECT_GE(exceeds, m_star) << i;
    EXPECT_LE(exceeds - limit, tol) << i;
    EXPECT_LE(std::stod(column(t, i, "s.tension.max_at_limit")), X);
  }
  // Resumable: the same command runs nothing again.
  const auto again = test::run_offdyn_cli("limits " + scene + " --channel s.tension --max 500 --over m=1:50 --tol 0.1 "
                                          "--grid k=1000 --grid g=9.81,7 --out " + out);
  ASSERT_EQ(again.code, 0);
  EXPECT_EQ(again.err.find("case 1/"), std::string::npos) << again.err;
  // The operability chart, where the interpreter offdyn uses has matplotlib.
  if (std::system((std::string(OFFDYN_PYTHON_EXE) + " -c 'import matplotlib' 2>/dev/null").c_str()) == 0) {
    EXPECT_TRUE(fs::exists(out + "/limits.png"));
  }
}

TEST(Limits, BadInputIsAnErrorBeforeTheSearch) {
  const std::string scene = write_scene("limbad", spring_scene()), out = tmp("limbad_out");
  auto refused = [&](const std::string& args, const std::string& says) {
    const auto r = test::run_offdyn_cli("limits " + scene + " " + args + " --quiet --out " + out);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
  };
  refused("--channel s.tensio --max 500 --over m=1:50", "did you mean 's.tension'");
  refused("--channel p.position --max 500 --over m=1:50", "several columns");
  refused("--channel s.tension --max 500 --over mass=1:50", "no parameter 'mass'");
  refused("--channel s.tension --max 500 --over m=50:1", "LO must be below HI");
  EXPECT_FALSE(fs::exists(out));
  // 2 m g = 98.1 N > 50 N at m = 5 already
  refused("--channel s.tension --max 50 --over m=5:50", "lower end already exceeds");
}

}  // namespace
