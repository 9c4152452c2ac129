// The tutorial (docs/tutorial.md): every step under examples/tutorial/
// validates, runs, and gives the numbers the tutorial quotes, each checked
// against the physics it illustrates.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/column_stats.hpp"
#include "tests/test_util.hpp"

namespace {

using nlohmann::json;

constexpr double g = 9.81;

struct StepRun {
  int code = -1;
  std::string log;
  json summary, statics;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  double at(std::size_t row, const std::string& col) const {
    const auto it = std::find(header.begin(), header.end(), col);
    EXPECT_NE(it, header.end()) << col;
    return it == header.end() ? NAN : rows.at(row).at(std::size_t(it - header.begin()));
  }
};

std::string slurp(const std::string& p) { return offdyn::test::read_text(p); }

int offdyn(const std::string& args, std::string& log) {  // stdout and stderr together
  const offdyn::test::CliRun r = offdyn::test::run_offdyn_cli(args);
  log = r.out + r.err;
  return r.code;
}

StepRun run_step(const std::string& step, const std::string& case_name = "") {
  const std::string scene = std::string(OFFDYN_SOURCE_DIR) + "/examples/tutorial/" + step + ".json";
  StepRun r;
  EXPECT_EQ(offdyn("validate " + scene, r.log), 0) << r.log;
  const std::string out = testing::TempDir() + "/tutorial_" + step + (case_name.empty() ? "" : "_" + case_name);
  r.code = offdyn("run " + scene + " -q --strict --out " + out + (case_name.empty() ? "" : " --case " + case_name), r.log);
  EXPECT_EQ(r.code, 0) << r.log;
  if (r.code != 0) return r;
  r.summary = json::parse(slurp(out + "/summary.json"));
  r.statics = json::parse(slurp(out + "/static.json"));
  std::istringstream csv(slurp(out + "/timeseries.csv"));
  std::string line;
  std::getline(csv, line);
  std::istringstream h(line);
  for (std::string c; std::getline(h, c, ',');) r.header.push_back(c);
  while (std::getline(csv, line)) {
    std::istringstream l(line);
    std::vector<double> row;
    for (std::string c; std::getline(l, c, ',');) row.push_back(std::stod(c));
    r.rows.push_back(row);
  }
  return r;
}

}  // namespace

// Step 1: the rope carries the hook's weight, stretched by m g L / EA.
TEST(Tutorial, Step1HangingHook) {
  const StepRun r = run_step("01_hanging_hook");
  ASSERT_EQ(r.code, 0);
  const double W = 1000 * g;
  // The static stage stops at 1e-6 of the weight (its default tolerance): 1e-2 N here.
  EXPECT_NEAR(r.statics["hoist.tension"].get<double>(), W, 1e-6 * W);
  EXPECT_NEAR(r.statics["hook.position.z"].get<double>(), 30 - 20 * (1 + W / 6.5e7), 1e-6 * 20 * W / 6.5e7);
  // Started at equilibrium, the dynamics stays there (to the statics' tolerance).
  EXPECT_NEAR(r.summary["channels"]["hoist.tension"]["max"].get<double>(), W, 1e-5 * W);
}

// Step 2: the deck carries the load; riding the heave its force swings by m A w^2.
TEST(Tutorial, Step2LoadOnDeck) {
  const StepRun r = run_step("02_load_on_deck");
  ASSERT_EQ(r.code, 0);
  const double W = 18000 * g, Aw2 = 0.75 * std::pow(2 * M_PI / 6, 2);
  EXPECT_NEAR(r.statics["deck.normal_force"].get<double>(), W, 1e-6 * W);
  EXPECT_EQ(r.statics["hoist.tension"].get<double>(), 0);  // the rope is slack
  // After the 6 s ramp the motion is the pure heave: over its last period the
  // load follows the deck (z = 0.75 sin) and the deck force is m (g - z'').
  double fmin = INFINITY, fmax = -INFINITY, zmax = -INFINITY;
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    if (r.at(i, "time") >= 14) {
      fmin = std::min(fmin, r.at(i, "deck.normal_force"));
      fmax = std::max(fmax, r.at(i, "deck.normal_force"));
      zmax = std::max(zmax, r.at(i, "load.position.z"));
    }
  // The contact spring (74 rad/s) follows the 1 rad/s heave quasi-statically:
  // measured within 0.02 % of m A w^2 on each side; 0.5 % allowed.
  EXPECT_NEAR(fmax, W + 18000 * Aw2, 0.005 * 18000 * Aw2);
  EXPECT_NEAR(fmin, W - 18000 * Aw2, 0.005 * 18000 * Aw2);
  // At the crest the deck presses with m (g - A w^2) over k: the load sits that much
  // below 0.75 m. Samples every 0.02 s miss the crest by at most 0.75 (1 - cos(w 0.01)) = 4e-5 m.
  EXPECT_NEAR(zmax, 0.75 - (W - 18000 * Aw2) / 1e8, 5e-5);
}

// Step 3: the lift: the rope snaps taut and the tension overshoots the weight.
TEST(Tutorial, Step3Lift) {
  const StepRun r = run_step("03_lift");
  ASSERT_EQ(r.code, 0);
  const double W = 18000 * g;
  std::size_t off = 0;
  while (off < r.rows.size() && r.at(off, "deck.normal_force") > 0) ++off;
  ASSERT_LT(off, r.rows.size()) << "the load never lifts off";
  const double t_off = r.at(off, "time");
  // The winch starts at 8 s and the slack is 1 m at 0.5 m/s: taut near 10 s, earlier as the deck rises.
  EXPECT_GT(t_off, 8.0);
  EXPECT_LT(t_off, 10.0 + 0.75 / 0.5);
  const double peak = r.summary["channels"]["hoist.tension"]["max"].get<double>();
  EXPECT_GT(peak, 1.5 * W);  // a snatch, not a gentle lift
  // Lifting at 0.5 m/s the load ends on the rope alone: tension about W (plus its bounce).
  const std::size_t last = r.rows.size() - 1;
  EXPECT_EQ(r.at(last, "deck.normal_force"), 0);
  EXPECT_NEAR(r.at(last, "hoist.tension"), W, 0.5 * W);
}

// Step 4: two falls over lossy sheaves: each sheave passes 98 % of the tension
// on while the rope runs (hauled in, the tension falls from the drum to the dead end).
TEST(Tutorial, Step4Reeving) {
  const StepRun r = run_step("04_reeving");
  ASSERT_EQ(r.code, 0);
  const std::size_t last = r.rows.size() - 1;  // hauling in at 0.5 m/s, the load hanging
  const double T0 = r.at(last, "hoist.segment_tension.0"), T1 = r.at(last, "hoist.segment_tension.1"),
               T2 = r.at(last, "hoist.segment_tension.2");
  // The loss is regularised as tanh(u / run_velocity) with u = 0.5 or 0.25 m/s
  // over the two sheaves and run_velocity 0.01: tanh(25) = 1 to 1e-21.
  EXPECT_NEAR(T1 / T0, 0.98, 1e-12);
  EXPECT_NEAR(T2 / T1, 0.98, 1e-12);
  EXPECT_EQ(r.statics["hoist.tension"].get<double>(), 0);  // at the start the rope is slack
}

// Step 5: the sling pattern and the cases.
TEST(Tutorial, Step5SlingsAndCases) {
  const StepRun base = run_step("05_slings_and_cases");
  ASSERT_EQ(base.code, 0);
  const double W = 18000 * g, Wh = 1000 * g;
  EXPECT_NEAR(base.statics["deck.normal_force"].get<double>(), W, 1e-5 * (W + Wh));
  EXPECT_NEAR(base.statics["hoist.tension"].get<double>(), Wh, 1e-5 * (W + Wh));
  const std::size_t last = base.rows.size() - 1;
  // Lifted on four equal slings, the container hangs level and each sling takes a quarter.
  EXPECT_EQ(base.at(last, "deck.normal_force"), 0);
  EXPECT_NEAR(base.at(last, "load.euler_zyx.x"), 0, 1e-6);
  EXPECT_NEAR(base.at(last, "load.euler_zyx.y"), 0, 1e-6);
  EXPECT_NEAR(base.at(last, "sling_A.tension") / base.at(last, "sling_C.tension"), 1, 1e-6);
  // Without sling C the centre of gravity lies on the diagonal B-D: B and D carry the
  // container, A goes slack (measured 9.8 N) and the container stays level.
  const StepRun three = run_step("05_slings_and_cases", "three-slings");
  ASSERT_EQ(three.code, 0);
  const std::size_t l3 = three.rows.size() - 1;
  EXPECT_LT(three.at(l3, "sling_A.tension"), 1e-3 * W);
  EXPECT_LT(std::abs(three.at(l3, "load.euler_zyx.y")), 0.01);
  // With the centre of gravity 0.6 m off the middle it hangs below the hook: pitched by
  // atan(0.6 / (h/2 + sqrt(L^2 - a^2 - b^2))) = 0.1637 rad. The lift leaves it swinging
  // +-0.06 rad with little damping; the mean over the last 8 s (four swings) is within 0.01 rad.
  const StepRun cog = run_step("05_slings_and_cases", "cog-offset");
  ASSERT_EQ(cog.code, 0);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < cog.rows.size(); ++i)
    if (cog.at(i, "time") >= 6) sum += cog.at(i, "load.euler_zyx.y"), ++n;
  EXPECT_NEAR(sum / n, std::atan(0.6 / (1.3 + std::sqrt(16 - 9 - 1.5625))), 0.01);
  for (const char* c : {"stiff-hoist", "calm-slow"}) EXPECT_EQ(run_step("05_slings_and_cases", c).code, 0) << c;
}

// Step 6: the shock absorber takes the snatch in its stroke; locked, the crane is rigid.
TEST(Tutorial, Step6AbsorberAndLock) {
  const StepRun with = run_step("06_absorber");
  ASSERT_EQ(with.code, 0);
  const StepRun locked = run_step("06_absorber", "absorber-off");
  ASSERT_EQ(locked.code, 0);
  const double peak = with.summary["channels"]["hoist.tension"]["max"].get<double>();
  const double peak_rigid = locked.summary["channels"]["hoist.tension"]["max"].get<double>();
  // The absorber works in its soft range (S1 = 70 kN to S2 = 98 kN over 0.5 m):
  // the stroke is well into it and the snatch is softer (measured 24 % lower).
  const double stroke = with.summary["channels"]["absorber.extension"]["max"].get<double>();
  EXPECT_GT(stroke, 0.1);
  EXPECT_LT(stroke, 0.52);  // never bottoming out at delta2
  EXPECT_LT(peak, 0.9 * peak_rigid);
  // Locked, the sheave does not move: the absorber never stretches.
  EXPECT_NEAR(locked.summary["channels"]["absorber.extension"]["max"].get<double>(), 0, 1e-9);
  // Hanging at the end (hauled in at 0.5 m/s, two falls of lossy sheaves), the absorber
  // holds the rope's pull on its sheave in its working range.
  const std::size_t last = with.rows.size() - 1;
  EXPECT_GT(with.at(last, "absorber.tension"), 7e4);
  EXPECT_LT(with.at(last, "absorber.tension"), 9.8e4);
}
