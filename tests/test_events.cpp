// output.events (engine/events.hpp): threshold episodes on output columns in
// summary.json, against an undamped spring-mass oscillator whose position
// x(t) = A cos(w t), velocity -A w sin(w t) and spring tension k x(t) are
// known in closed form, so every episode's start, end and extreme is too.
//
// m = 2 kg, k = 200 N/m (w = 10 rad/s), A = 0.1 m, rk4 at dt = 1e-3: the
// solver's error is below 1e-9 m over these runs (V1 in test_verification
// bounds it by A t w (w h)^4 / 120 = 1e-10 m a second), far below every
// tolerance here, which are set by the output sampling (h = output.dt = 0.01 s).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/checkpoint.hpp"
#include "engine/events.hpp"
#include "engine/runner.hpp"
#include "engine/stages.hpp"
#include "tests/test_util.hpp"

namespace {

using namespace offdyn;
using nlohmann::json;

constexpr double kA = 0.1, kW = 10, kH = 0.01, kPi = 3.14159265358979323846;

std::string tmp(const std::string& name) {
  return testing::TempDir() + "/events_" + std::to_string(getpid()) + "_" + name;
}

// The oscillator, with `events` (JSON text) and the stages' lengths.
// `analysis` replaces the stages where given.
std::string oscillator(const std::string& events, std::vector<double> stages = {1.0}, const std::string& extra = "",
                       const std::string& analysis = "") {
  std::ostringstream s;
  s << R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 2, "position": [0.1, 0, 0] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [-1, 0, 0], "to": "m", "stiffness": 200,
                  "free_length": 1 } ],
    "analysis": [)";
  for (std::size_t i = 0; i < stages.size(); ++i)
    s << (i ? ", " : "") << R"({ "type": "dynamic", "t_end": )" << stages[i]
      << R"(, "solver": { "type": "rk4", "dt": 1e-3 } })";
  s << analysis;
  s << R"( ],
    "output": { "dt": 0.01, "channels": ["k.tension"], "events": )" << events << extra << " } }";
  return s.str();
}

struct Outcome {
  int code = -1;
  json summary;
  std::string log;
};

Outcome run(const Model& model, const std::string& dir, bool resume = false, RowObserver* observer = nullptr) {
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  opt.resume = resume;
  opt.observer = observer;
  std::ostringstream log;
  opt.log = &log;
  clear_stop();
  Outcome o;
  o.code = run_model(model, opt);
  clear_stop();
  o.log = log.str();
  o.summary = json::parse(test::read_text(dir + "/summary.json"));
  return o;
}

Outcome run(const std::string& scene, const std::string& name) {
  auto model = test::compile_ok(scene);
  if (!model) return {};
  return run(*model, tmp(name));
}

// Linear interpolation between samples h apart misplaces the crossing of a
// smooth f by at most max|f''| h^2 / 8 in value, so by that over the slope
// |f'| at the crossing in time (to first order; the slope varies by
// |f''| h over an interval, 1 % here, covered by the factor 1.1).
double interpolation_bound(double curvature, double slope) { return 1.1 * curvature * kH * kH / (8 * std::abs(slope)); }

// The episodes of "A cos(w t) below L" over [0, t_end]: w t in (phi, 2 pi - phi) + 2 pi n.
std::vector<std::pair<double, double>> cos_below(double L, double t_end) {
  const double phi = std::acos(L / kA);
  std::vector<std::pair<double, double>> out;
  for (int n = 0; (phi + 2 * kPi * n) / kW < t_end; ++n)
    out.push_back({(phi + 2 * kPi * n) / kW, (2 * kPi - phi + 2 * kPi * n) / kW});
  return out;
}

TEST(Events, ValueEpisodesOfAnOscillatorAreWhereTheCosineSaysAndTheRunReportsThem) {
  // "low": x below 0.05 (cos < 1/2), an episode open at t_end = 1 s (w t = 10 rad,
  // 10 - 2 pi = 3.72 in (pi/3, 5 pi/3)); "high": the tension (20 cos) above 15,
  // from the first sample; neither column is in output.channels.
  const Outcome o = run(oscillator(R"([
      { "name": "low", "channel": "m.position.x", "below": 0.05 },
      { "name": "high", "channel": "k.tension", "above": 15 },
      { "name": "vel", "channel": "m.velocity.x", "below": -0.5 } ])"), "value");
  ASSERT_EQ(o.code, 0) << o.log;
  const json& low = o.summary["events"]["low"];
  const auto expect = cos_below(0.05, 1.0);
  ASSERT_EQ(expect.size(), 2u);
  ASSERT_EQ(low["count"], 2) << low.dump(2);
  ASSERT_EQ(low["episodes"].size(), 2u);
  EXPECT_EQ(low["channel"], "m.position.x");
  EXPECT_EQ(low["condition"], "below 0.05");
  EXPECT_EQ(low["samples"], 101);
  EXPECT_EQ(low["truncated"], false);
  // At the crossing of 0.05: |x''| <= A w^2, |x'| = A w sin(pi/3).
  const double tol = interpolation_bound(kA * kW * kW, kA * kW * std::sin(kPi / 3));
  const json& e0 = low["episodes"][0];
  EXPECT_NEAR(e0["start"].get<double>(), expect[0].first, tol);
  EXPECT_NEAR(e0["end"].get<double>(), expect[0].second, tol);
  EXPECT_NEAR(low["first"].get<double>(), expect[0].first, tol);
  // The extreme: the sample nearest the trough at pi/w (within h/2), where
  // the solver's x is A cos(w t) to 1e-9 m; A cos(w h/2) bounds it from below.
  EXPECT_NEAR(e0["extreme_time"].get<double>(), kPi / kW, kH / 2 + 1e-12);
  EXPECT_NEAR(e0["extreme"].get<double>(), kA * std::cos(kW * e0["extreme_time"].get<double>()), 1e-9);
  EXPECT_LE(e0["extreme"].get<double>(), -kA * std::cos(kW * kH / 2) + 1e-9);
  const json& e1 = low["episodes"][1];
  EXPECT_NEAR(e1["start"].get<double>(), expect[1].first, tol);
  EXPECT_TRUE(e1["end"].is_null());
  EXPECT_EQ(e1["open"], true);
  EXPECT_FALSE(e0.contains("open"));
  EXPECT_NEAR(low["total_duration"].get<double>(), (expect[0].second - expect[0].first) + (1.0 - expect[1].first),
              2 * tol);
  // "high": cos(w t) > 3/4 from t = 0 (the first sample: no crossing to place) to acos(3/4)/w, and around 2 pi/w.
  const json& high = o.summary["events"]["high"];
  const double phi = std::acos(0.75);
  const double tol_high = interpolation_bound(200 * kA * kW * kW, 200 * kA * kW * std::sin(phi));
  ASSERT_EQ(high["count"], 2) << high.dump(2);
  EXPECT_EQ(high["episodes"][0]["start"], 0.0);
  EXPECT_NEAR(high["episodes"][0]["end"].get<double>(), phi / kW, tol_high);
  EXPECT_NEAR(high["episodes"][0]["extreme"].get<double>(), 20.0, 1e-9);  // the start: x(0) = A, k A = 20 N
  EXPECT_NEAR(high["episodes"][1]["start"].get<double>(), (2 * kPi - phi) / kW, tol_high);
  EXPECT_NEAR(high["episodes"][1]["end"].get<double>(), (2 * kPi + phi) / kW, tol_high);
  EXPECT_NEAR(high["episodes"][1]["extreme"].get<double>(), 20.0, 20 * (1 - std::cos(kW * kH / 2)) + 1e-7);
  // "vel": -A w sin(w t) below -0.5: w t in (pi/6, 5 pi/6) + 2 pi n.
  const json& vel = o.summary["events"]["vel"];
  const double tol_vel = interpolation_bound(kA * kW * kW * kW, kA * kW * kW * std::cos(kPi / 6));
  ASSERT_EQ(vel["count"], 2) << vel.dump(2);
  for (int n = 0; n < 2; ++n) {
    EXPECT_NEAR(vel["episodes"][n]["start"].get<double>(), (kPi / 6 + 2 * kPi * n) / kW, tol_vel);
    EXPECT_NEAR(vel["episodes"][n]["end"].get<double>(), (5 * kPi / 6 + 2 * kPi * n) / kW, tol_vel);
  }
  // The columns written are output.channels' alone; the run says what it found.
  EXPECT_EQ(test::read_csv(tmp("value") + "/timeseries.csv").header, (std::vector<std::string>{"time", "k.tension"}));
  char line[128];
  std::snprintf(line, sizeof line, "offdyn: event low: 2 episodes, first at %.6g s (m.position.x below 0.05)",
                low["first"].get<double>());
  EXPECT_NE(o.log.find(line), std::string::npos) << o.log;
  EXPECT_NE(o.log.find("still going on at the end"), std::string::npos) << o.log;
}

TEST(Events, RateEpisodesFollowTheVelocity) {
  // The rate of x from consecutive samples: for A cos(w t) exactly
  // -A w sinc(w h/2) sin(w t_mid) at the midpoints t_mid. "in": below -0.5
  // m/s (sin(w t) > 1/2: w t in (pi/6, 5 pi/6)); "out": above 0.5.
  const Outcome o = run(oscillator(R"([
      { "name": "in", "channel": "m.position.x", "rate_below": -0.5 },
      { "name": "out", "channel": "m.position.x", "rate_above": 0.5 } ])"), "rate");
  ASSERT_EQ(o.code, 0) << o.log;
  const double sinc = std::sin(kW * kH / 2) / (kW * kH / 2);
  // The crossing of the sampled rate (of amplitude A w sinc) is later than
  // the velocity's by (asin(0.5/sinc) - pi/6)/w (2e-5 s), and interpolated
  // between midpoints: |r''| <= A w^3, |r'| = A w^2 cos(pi/6).
  const double shift = (std::asin(0.5 / sinc) - kPi / 6) / kW;
  const double tol = shift + interpolation_bound(kA * kW * kW * kW, kA * kW * kW * std::cos(kPi / 6));
  const json& in = o.summary["events"]["in"];
  ASSERT_EQ(in["count"], 2) << in.dump(2);
  EXPECT_EQ(in["condition"], "rate_below -0.5");
  for (int n = 0; n < 2; ++n) {
    const json& e = in["episodes"][n];
    EXPECT_NEAR(e["start"].get<double>(), (kPi / 6 + 2 * kPi * n) / kW, tol);
    EXPECT_NEAR(e["end"].get<double>(), (5 * kPi / 6 + 2 * kPi * n) / kW, tol);
    // The fastest: the midpoint nearest pi/(2w) (within h/2), where the
    // rate is -A w sinc cos(w (t - pi/(2w))).
    const double tm = e["extreme_time"].get<double>(), peak = (kPi / 2 + 2 * kPi * n) / kW;
    EXPECT_NEAR(tm, peak, kH / 2 + 1e-12);
    EXPECT_NEAR(e["extreme"].get<double>(), -kA * kW * sinc * std::cos(kW * (tm - peak)), 1e-7);
  }
  // "out": sin(w t) < -1/2: w t in (7 pi/6, 11 pi/6); the second opens at
  // 19 pi/6 / w = 0.9948 s, just before the last midpoint (0.995 s, rate 0.501): open at the end.
  const json& out = o.summary["events"]["out"];
  ASSERT_EQ(out["count"], 2) << out.dump(2);
  EXPECT_NEAR(out["episodes"][1]["start"].get<double>(), 19 * kPi / 6 / kW, tol);
  EXPECT_EQ(out["episodes"][1]["open"], true);
  EXPECT_NEAR(out["episodes"][0]["start"].get<double>(), 7 * kPi / 6 / kW, tol);
  EXPECT_NEAR(out["episodes"][0]["end"].get<double>(), 11 * kPi / 6 / kW, tol);
  EXPECT_NEAR(out["episodes"][0]["extreme"].get<double>(), kA * kW * sinc, kA * kW * (kW * kH / 2) * (kW * kH / 2) / 2);
}

TEST(Events, HysteresisEndsAnEpisodeAtClearAndStopsChatter) {
  // One oscillator: "below 0.05, clear 0.08" ends where cos(w t) is back at 0.8.
  const Outcome a = run(oscillator(R"([ { "name": "h", "channel": "m.position.x", "below": 0.05, "clear": 0.08 } ])"),
                        "clear");
  ASSERT_EQ(a.code, 0) << a.log;
  const json& h = a.summary["events"]["h"];
  ASSERT_EQ(h["count"], 2) << h.dump(2);
  const double end = (2 * kPi - std::acos(0.8)) / kW;
  EXPECT_NEAR(h["episodes"][0]["start"].get<double>(), std::acos(0.5) / kW,
              interpolation_bound(kA * kW * kW, kA * kW * std::sin(kPi / 3)));
  EXPECT_NEAR(h["episodes"][0]["end"].get<double>(), end, interpolation_bound(kA * kW * kW, kA * kW * 0.6));
  EXPECT_EQ(h["clear"], 0.08);

  // Two oscillators, their tensions summed (output.sums): 20 cos(10 t) + 10 cos(40 t).
  // The fast one's slope (up to 400 N/s) beats the slow one's (173 N/s) where
  // the sum crosses 10 N, so "below 10" alone goes on and off three times
  // per slow period; with "clear": 25 (reached near each slow crest, where the
  // sum is 30) it is one episode per period.
  const std::string scene = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "m1", "type": "point_mass", "mass": 2, "position": [0.1, 0, 0] },
                { "name": "m2", "type": "point_mass", "mass": 0.125, "position": [0.05, 5, 0] } ],
    "forces": [ { "name": "k1", "type": "spring_damper", "from": [-1, 0, 0], "to": "m1", "stiffness": 200,
                  "free_length": 1 },
                { "name": "k2", "type": "spring_damper", "from": [-1, 5, 0], "to": "m2", "stiffness": 200,
                  "free_length": 1 } ],
    "analysis": [ { "type": "dynamic", "t_end": 1.2, "solver": { "type": "rk4", "dt": 2.5e-4 } } ],
    "output": { "dt": 0.01, "sums": { "both.tension": ["k1.tension", "k2.tension"] }, "events": [
      { "name": "raw", "channel": "both.tension", "below": 10 },
      { "name": "held", "channel": "both.tension", "below": 10, "clear": 25 } ] } })";
  const Outcome b = run(scene, "chatter");
  ASSERT_EQ(b.code, 0) << b.log;
  // The reference: the same state machine on the exact sum, in continuous
  // time (scanned at 1e-5 s, each change refined by bisection).
  auto f = [](double t) { return 20 * std::cos(10 * t) + 10 * std::cos(40 * t); };
  std::vector<std::pair<double, double>> ref;
  bool on = false;
  double t_on = 0;
  for (double t = 0, step = 1e-5; t < 1.2; t += step) {
    const bool flips = on ? f(t + step) >= 25 : f(t + step) < 10;
    if (!flips) continue;
    double lo = t, hi = t + step;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((on ? f(mid) >= 25 : f(mid) < 10) ? hi : lo) = mid;
    }
    if (on) ref.push_back({t_on, hi});
    else t_on = hi;
    on = !on;
  }
  const json& held = b.summary["events"]["held"];
  ASSERT_EQ(ref.size(), 1u);  // [0.1.., 0.6..], the second still going on at 1.2 s
  ASSERT_TRUE(on);
  ASSERT_EQ(held["count"], 2) << held.dump(2);
  // Within output.dt: near the crossings the ripple's curvature (16000 N/s^2)
  // makes the interpolation bound of the smooth cases loose; the sample
  // grid itself places them to h.
  EXPECT_NEAR(held["episodes"][0]["start"].get<double>(), ref[0].first, kH);
  EXPECT_NEAR(held["episodes"][0]["end"].get<double>(), ref[0].second, kH);
  EXPECT_NEAR(held["episodes"][1]["start"].get<double>(), t_on, kH);
  EXPECT_EQ(held["episodes"][1]["open"], true);
  EXPECT_GT(b.summary["events"]["raw"]["count"].get<int>(), 2 * held["count"].get<int>())
      << b.summary["events"]["raw"].dump(2);
}

TEST(Events, MinDurationDropsShortEpisodes) {
  // x below -0.09 (cos < -0.9) lasts 2 acos(0.9)/w = 0.0902 s, twice in 1 s.
  const Outcome o = run(oscillator(R"([
      { "name": "short", "channel": "m.position.x", "below": -0.09, "min_duration": 0.1 },
      { "name": "long_enough", "channel": "m.position.x", "below": -0.09, "min_duration": 0.05 } ])"), "min");
  ASSERT_EQ(o.code, 0) << o.log;
  const json& s = o.summary["events"]["short"];
  EXPECT_EQ(s["count"], 0);
  EXPECT_TRUE(s["first"].is_null());
  EXPECT_TRUE(s["episodes"].empty());
  EXPECT_EQ(s["total_duration"], 0.0);
  const json& l = o.summary["events"]["long_enough"];
  ASSERT_EQ(l["count"], 2) << l.dump(2);
  const double d = 2 * std::acos(0.9) / kW, tol = interpolation_bound(kA * kW * kW, kA * kW * std::sin(std::acos(0.9)));
  for (int n = 0; n < 2; ++n) EXPECT_NEAR(l["episodes"][n]["duration"].get<double>(), d, 2 * tol);
  EXPECT_EQ(o.log.find("event short"), std::string::npos) << o.log;  // none found: no line
}

TEST(Events, StaticStagesAreNotEvaluatedAndAFailedRunKeepsItsEvents) {
  // Statics alone: the equilibrium x = 0 is below 0.05, but no dynamic sample is.
  const std::string statics =
      oscillator(R"([ { "name": "low", "channel": "m.position.x", "below": 0.05 } ])", {}, "", R"({ "type": "static" })");
  const Outcome s = run(statics, "statics");
  ASSERT_EQ(s.code, 0) << s.log;
  EXPECT_EQ(s.summary["rows"], 1);
  EXPECT_EQ(s.summary["events"]["low"]["samples"], 0);
  EXPECT_EQ(s.summary["events"]["low"]["count"], 0);
  // A run that diverges (|velocity| past 0.9 m/s at asin(0.9)/w = 0.112 s):
  // exit 3, and the episode that began at 0.105 s is in summary.json, open.
  const Outcome f = run(oscillator(R"([ { "name": "low", "channel": "m.position.x", "below": 0.05 } ])", {1.0},
                                   R"(, "divergence_limit": 0.9)"),
                        "failed");
  ASSERT_EQ(f.code, 3) << f.log;
  EXPECT_EQ(f.summary["status"], "failed");
  const json& low = f.summary["events"]["low"];
  ASSERT_EQ(low["count"], 1) << f.summary.dump(2);
  EXPECT_EQ(low["episodes"][0]["open"], true);
  EXPECT_NEAR(low["first"].get<double>(), kPi / 3 / kW, interpolation_bound(kA * kW * kW, kA * kW * std::sin(kPi / 3)));
}

TEST(Events, NothingReachesAcrossAStaticStage) {
  // 0.3 s of the oscillator, a static stage of "time" 0.2 s (the next stage
  // starts at t = 0.5 s, at the equilibrium x = 0, at rest), 0.3 s more at rest.
  // Across the static stage x goes from A cos(3) = -0.099 m to 0 in 0.2 s of
  // time: a "rate" of +0.49 m/s no dynamics made, and within stage 1 the rate
  // stays below 0.05 (sin(w t) < -0.05 only from 0.319 s). "neg" (x below
  // -0.05, from 2 pi/3 / w) is open at the static stage and ends at the first
  // sample after it: nothing is known between, so no interpolation.
  const Outcome o = run(oscillator(R"([
      { "name": "jump", "channel": "m.position.x", "rate_above": 0.05 },
      { "name": "neg", "channel": "m.position.x", "below": -0.05 } ])", {0.3}, "",
                                   R"(, { "type": "static", "time": 0.2 },
                                        { "type": "dynamic", "t_end": 0.3, "solver": { "type": "rk4", "dt": 1e-3 } })"),
                        "across");
  ASSERT_EQ(o.code, 0) << o.log;
  EXPECT_EQ(o.summary["events"]["jump"]["count"], 0) << o.summary["events"].dump(2);
  const json& neg = o.summary["events"]["neg"];
  ASSERT_EQ(neg["count"], 1) << neg.dump(2);
  EXPECT_NEAR(neg["episodes"][0]["start"].get<double>(), 2 * kPi / 3 / kW,
              interpolation_bound(kA * kW * kW, kA * kW * std::sin(2 * kPi / 3)));
  EXPECT_NEAR(neg["episodes"][0]["end"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(neg["samples"], 31 + 31);
}

TEST(Events, BadDetectorsAreErrorsAtTheirKeys) {
  auto errors = [](const std::string& events) { return test::compile_errors(oscillator(events)); };
  std::string e = errors(R"([ { "name": "a", "channel": "m.positon.x", "below": 1 } ])");
  EXPECT_NE(e.find("/output/events/0/channel: no output column named 'm.positon.x'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'm.position.x'?"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "m.speed.x", "below": 1 } ])");
  EXPECT_NE(e.find("columns of 'm': m.position.x"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "m.position", "below": 1 } ])");
  EXPECT_NE(e.find("/output/events/0/channel: channel 'm.position' has 3 columns"), std::string::npos) << e;
  EXPECT_NE(e.find("m.position.x ... m.position.z"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension", "below": 1, "rate_above": 2 } ])");
  EXPECT_NE(e.find("/output/events/0/rate_above: event 'a' has two conditions"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension" } ])");
  EXPECT_NE(e.find("/output/events/0: event 'a' has no condition"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension", "below": 10, "clear": 5 } ])");
  EXPECT_NE(e.find("/output/events/0/clear: clear is on the wrong side"), std::string::npos) << e;
  EXPECT_NE(e.find("clear >= 10"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension", "above": 10, "clear": 12 } ])");
  EXPECT_NE(e.find("clear <= 10"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension", "below": 10, "treshold": 5 } ])");
  EXPECT_NE(e.find("/output/events/0/treshold: unknown key"), std::string::npos) << e;
  e = errors(R"([ { "name": "a", "channel": "k.tension", "below": 1 }, { "name": "a", "channel": "k.tension", "above": 1 } ])");
  EXPECT_NE(e.find("/output/events/1/name: two events named 'a'"), std::string::npos) << e;
  e = errors(R"([ { "channel": "k.tension", "below": 1, "min_duration": -1 } ])");
  EXPECT_NE(e.find("needs 'name'"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/events/0/min_duration"), std::string::npos) << e;
  // The program: exit 2, the place in the file.
  const std::string file = tmp("bad.json"), text = oscillator(R"([ { "name": "a", "channel": "m.positon.x", "below": 1 } ])");
  std::ofstream(file) << text;
  const auto r = test::run_offdyn_cli("run " + file + " --quiet --out " + tmp("bad_out"));
  EXPECT_EQ(r.code, 2) << r.err;
  const auto at = text.find("\"m.positon.x\"");
  const std::string line = std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n'));
  EXPECT_NE(r.err.find(file + ":" + line + ":"), std::string::npos) << r.err;  // the line of the channel
  EXPECT_NE(r.err.find("/output/events/0/channel"), std::string::npos) << r.err;
}

// The detectors on their own, on a square wave (0, then 1, ... one sample
// each): 1250 episodes of "below 0.5", of which 1000 are kept, the count
// exact; a copy restored from the state halfway goes on to the same summary.
TEST(Events, ManyEpisodesAreCountedAndTheFirstThousandKept) {
  Model m;
  m.channels.push_back({"w.value", 1, "-", Channel::Source::Element, 0});
  EventSpec spec;
  spec.name = "low", spec.column = "w.value", spec.channel = 0, spec.threshold = spec.clear = 0.5;
  m.events.push_back(spec);
  EventDetectors a(m), b(m);
  for (EventDetectors* d : {&a, &b}) d->bind([](const Channel*) { return 0; });
  for (int i = 0; i < 2500; ++i) {
    const double v = i % 2;
    a.observe(i * 0.1, &v);
    if (i == 1234) ASSERT_TRUE(b.restore(a.state()));
    if (i > 1234) b.observe(i * 0.1, &v);
  }
  const json s = a.summary()["low"];
  EXPECT_EQ(s["count"], 1250);
  EXPECT_EQ(s["episodes"].size(), EventDetectors::kMaxEpisodes);
  EXPECT_EQ(s["truncated"], true);
  // Each from its sample (the first: there is none before) to halfway to the next.
  EXPECT_EQ(s["episodes"][0]["start"], 0.0);
  EXPECT_NEAR(s["episodes"][1]["start"].get<double>(), 0.15, 1e-12);
  EXPECT_NEAR(s["episodes"][1]["end"].get<double>(), 0.25, 1e-12);
  EXPECT_NEAR(s["total_duration"].get<double>(), 0.05 + 1249 * 0.1, 1e-9);
  EXPECT_TRUE(a.summary() == b.summary());
  EXPECT_FALSE(b.restore(json::object()));  // not a state of these detectors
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

TEST(Events, AResumedRunReportsTheSameEvents) {
  // Two dynamic stages of 0.6 s; stopped inside an episode in either, then resumed.
  auto model = test::compile_ok(oscillator(R"([
      { "name": "low", "channel": "m.position.x", "below": 0.05, "clear": 0.06 },
      { "name": "in", "channel": "m.position.x", "rate_below": -0.5 },
      { "name": "high", "channel": "k.tension", "above": 15, "min_duration": 0.05 } ])", {0.6, 0.6},
                                           R"(, "checkpoint_every": 0.1)"));
  ASSERT_TRUE(model);
  const Outcome ref = run(*model, tmp("ck_ref"));
  ASSERT_EQ(ref.code, 0) << ref.log;
  ASSERT_EQ(ref.summary["events"]["low"]["count"], 2);
  // Rows 1-61: the first stage (t = 0 ... 0.6), 62-122 the second (0.6 again, ...).
  for (long at : {30L, 90L}) {
    SCOPED_TRACE(at);
    const std::string dir = tmp("ck_" + std::to_string(at));
    StopAtRow stop(at);
    ASSERT_EQ(run(*model, dir, false, &stop).code, kExitInterrupted);
    const Outcome resumed = run(*model, dir, true);
    ASSERT_EQ(resumed.code, 0) << resumed.log;
    EXPECT_GT(resumed.summary["resumed_from"].get<double>(), 0.1);
    EXPECT_TRUE(resumed.summary["events"] == ref.summary["events"])
        << resumed.summary["events"].dump(2) << "\nagainst\n" << ref.summary["events"].dump(2);
  }
}

}  // namespace
