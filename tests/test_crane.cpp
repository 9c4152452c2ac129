// The crane's parts against closed forms (issue 14): reeving, the winch and
// its drum over many turns, the absorber in series with a rope, lift-off
// from a heaving deck; and the shipped crane scene's static checks.
#include <cmath>
#include <map>

#include "elements/absorber_characteristic.hpp"
#include "engine/stages.hpp"
#include "test_util.hpp"

namespace offdyn {
namespace {

constexpr double g = 9.81;

// Records named channels at every output time of a run of all stages.
struct ChannelLog : OutputSink {
  System* sys = nullptr;
  std::vector<std::string> names;
  std::vector<double> t;
  std::map<std::string, std::vector<double>> v;  // first component of each channel
  std::map<std::string, std::vector<double>> z;  // the z component of vector channels
  void sample(double time, const double* state) override {
    std::vector<double> y(state, state + sys->size());
    t.push_back(time);
    for (const auto& n : names) {
      const std::vector<double> c = test::channel_value(*sys, n, time, y);
      v[n].push_back(c[0]);
      if (c.size() == 3) z[n].push_back(c[2]);
    }
  }
  double max(const std::string& n) const {
    double m = -1e300;
    for (double x : v.at(n)) m = std::max(m, x);
    return m;
  }
};

struct Run {
  std::unique_ptr<Model> model;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  double t = 0;
  ChannelLog log;
  std::string error;
};

std::unique_ptr<Run> run(const std::string& scene, std::vector<std::string> channels, const std::string& c = "") {
  auto r = std::make_unique<Run>();
  Diagnostics diag;
  r->model = test::compile(scene, diag, c);
  EXPECT_TRUE(diag.ok()) << diag.format("scene", SourceMap::build(scene));
  if (!r->model) return r;
  r->sys = std::make_unique<System>(*r->model);
  r->y = r->sys->initial_state();
  r->log.sys = r->sys.get();
  r->log.names = std::move(channels);
  r->error = offdyn::run_stages(*r->model, *r->sys, r->y, r->t, r->log);
  return r;
}

// n falls between a fixed tip and a hanging block: the static tension of
// each fall is m g / n (the solver's tolerance, 1e-6 of the weight).
TEST(Reeving, StaticTensionOfNFallsIsWeightOverN) {
  for (int n : {1, 2, 4, 6}) {
    const std::string scene = R"({
      "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 30] } },
                  { "name": "hook", "type": "point_mass", "mass": 18000, "position": [0, 0, 0] } ],
      "forces": [ { "name": "hoist", "type": "rope", "path": ["ground.tip", "hook"], "EA": 4e7,
                    "parts": [)" + std::to_string(n) + R"(] } ],
      "analysis": [ { "type": "static" } ] })";
    auto r = run(scene, {"hoist.tension"});
    ASSERT_EQ(r->error, "");
    const double T = test::channel_value(*r->sys, "hoist.tension", r->t, r->y)[0];
    EXPECT_NEAR(T, 18000 * g / n, 1e-5 * 18000 * g) << n << " falls";
  }
}

// A snatch: the hook falls onto n taut falls at v0. The exact 1-DOF answer
// with k = n^2 EA / L (L: all falls together): peak hook force
// m g + sqrt((m g)^2 + k m v0^2) and the half period pi/omega from first
// tension to slack. rk4 at dt = 1e-4 (omega dt = 1e-3: error ~1e-12);
// the output interval of 1 ms limits the peak's sampling to
// (omega * 0.5 ms)^2 / 2 = 5e-5 relative, the slack time to 1 ms.
TEST(Reeving, SnatchOnNFallsMatchesTheOneDegreeOfFreedomSolution) {
  const double m = 18000, EA = 4e7, H = 30, v0 = 0.6;
  for (int n : {1, 4}) {
    const double L = n * H, k = n * n * EA / L, w = std::sqrt(k / m);
    const std::string scene = R"({
      "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 30] } },
                  { "name": "hook", "type": "point_mass", "mass": 18000, "position": [0, 0, 0],
                    "velocity": [0, 0, -0.6] } ],
      "forces": [ { "name": "hoist", "type": "rope", "path": ["ground.tip", "hook"], "EA": 4e7,
                    "parts": [)" + std::to_string(n) + R"(] } ],
      "analysis": [ { "type": "dynamic", "t_end": 1.2, "solver": { "type": "rk4", "dt": 1e-4 } } ],
      "output": { "dt": 0.001 } })";
    auto r = run(scene, {"hoist.tension"});
    ASSERT_EQ(r->error, "");
    const double peak = m * g + std::sqrt(m * g * m * g + k * m * v0 * v0);
    EXPECT_NEAR(n * r->log.max("hoist.tension"), peak, 1e-4 * peak) << n << " falls";
    // x(t) = mg/k + A sin(w t - phi) from x(0) = 0, x'(0) = v0: slack again where x returns to 0.
    const double A = std::hypot(m * g / k, v0 / w), phi = std::asin(m * g / k / A);
    const double t_slack = (M_PI + 2 * phi) / w;
    double t_seen = -1;
    const auto& T = r->log.v.at("hoist.tension");
    for (std::size_t i = 1; i < T.size(); ++i)
      if (T[i - 1] > 0 && T[i] == 0) { t_seen = r->log.t[i]; break; }
    EXPECT_NEAR(t_seen, t_slack, 1.5e-3) << n << " falls";
  }
}

// A drum of inertia J hoisting a hanging mass m on one fall under a constant
// motor torque M: the mass rises at a = (M - m g r) r / (J + m r^2). The
// statics hold the drum on its lock (the rope pre-stretched to m g); the
// rope's damping (15 % of critical) settles the small oscillation of the
// step in tension, whose share of the rise by t = 2 s is below 1e-4. The
// load starts 20 m below the tip and rises 6.4 m.
std::string winch_scene(const std::string& torque, double t_end, const std::string& solver) {
  return R"({
    "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 20] } },
                { "name": "drum", "type": "rigid", "mass": 2000, "inertia": [300, 300, 500],
                  "position": [-5, 0, 20] },
                { "name": "load", "type": "point_mass", "mass": 5000, "position": [0, 0, 0] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["drum", "ground.tip", "load"], "EA": 2e8,
                  "damping": 2e5 },
                { "name": "w", "type": "winch", "rope": "hoist", "joint": "hinge", "radius": 0.4,
                  "torque": )" + torque + R"( } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "drum", "axis": [0, 0, 1],
                  "lock": true } ],
    "analysis": [ { "type": "static" },
                  { "type": "dynamic", "t_end": )" + std::to_string(t_end) + R"(, "release": ["hinge.lock"],
                    "solver": )" + solver + R"( } ],
    "output": { "dt": 0.01 } })";
}

TEST(Winch, ConstantTorqueLiftsAtTheRigidBodyAcceleration) {
  const double J = 500, m = 5000, r = 0.4, M = 30000;
  const double a = (M - m * g * r) * r / (J + m * r * r);
  auto run1 = run(winch_scene("30000", 2.0, R"({ "type": "rk4", "dt": 2e-4 })"),
                  {"load.position", "w.angle", "w.speed", "hoist.unstretched_length", "w.tension"});
  ASSERT_EQ(run1->error, "");
  const double z0 = run1->log.z.at("load.position").front();  // after the statics (the rope stretched)
  const double z_end = test::channel_value(*run1->sys, "load.position", run1->t, run1->y)[2];
  const double theta = test::channel_value(*run1->sys, "w.angle", run1->t, run1->y)[0];
  // Rise: 1/2 a t^2; 1e-4: the rope's stretch changes by m (g + a) (L0 - r theta) / EA - m g L0 / EA
  // = -0.3 mm as the tension grows and the rope shortens, and the damped ring of the step in tension.
  EXPECT_NEAR(z_end - z0, 0.5 * a * 4, 1e-4 * 0.5 * a * 4);
  // The drum turned many times: the angle counts every turn, and the rope's
  // length lost r theta (the rise is r theta less the change of stretch).
  EXPECT_GT(theta, 4 * M_PI);
  EXPECT_NEAR(theta, 0.5 * a * 4 / r, 1e-3 * theta);
  const double L = test::channel_value(*run1->sys, "hoist.unstretched_length", run1->t, run1->y)[0];
  const double L0 = run1->log.v.at("hoist.unstretched_length").front();
  EXPECT_NEAR(L0 - L, r * theta, 1e-9 * L0);
  EXPECT_NEAR(test::channel_value(*run1->sys, "w.speed", run1->t, run1->y)[0], a * 2 / r, 2e-3 * a * 2 / r);
  // Tension m (g + a) while accelerating, within the damped oscillation (1e-3).
  EXPECT_NEAR(test::channel_value(*run1->sys, "w.tension", run1->t, run1->y)[0], m * (g + a), 1e-3 * m * (g + a));
}

// The same lift with generalized_alpha gives the same angle: the history
// is committed per accepted step by either solver (agreement to the
// solvers' own error, 1e-4 of the angle).
TEST(Winch, AngleIsTheSameWithImplicitAndExplicitSolvers) {
  auto a = run(winch_scene("30000", 2.0, R"({ "type": "rk4", "dt": 2e-4 })"), {"w.angle"});
  auto b = run(winch_scene("30000", 2.0, R"({ "type": "generalized_alpha", "dt": 1e-3 })"), {"w.angle"});
  auto c = run(winch_scene("30000", 2.0, R"({ "type": "dopri5", "rtol": 1e-7 })"), {"w.angle"});
  ASSERT_EQ(a->error, "");
  ASSERT_EQ(b->error, "");
  ASSERT_EQ(c->error, "");
  const double ta = a->log.v.at("w.angle").back();
  EXPECT_NEAR(b->log.v.at("w.angle").back(), ta, 1e-4 * ta);
  EXPECT_NEAR(c->log.v.at("w.angle").back(), ta, 1e-4 * ta);
}

// A falling torque-speed line M(w) = M0 (1 - w / w0): the hook reaches the
// terminal speed where M(w) = m g r, w* = w0 (1 - m g r / M0); the approach
// is exponential with time constant (J + m r^2) w0 / M0 = 0.13 s, so by
// 6 s the difference is below 1e-6 of w*. The hook rises faster than r w*
// by the rate at which the shortening rope sheds its stretch m g L / EA:
// r w* m g / EA (2.5e-4 of it).
TEST(Winch, FallingTorqueSpeedLineGivesTheTerminalSpeed) {
  const double m = 5000, r = 0.4, M0 = 40000, w0 = 4.0;
  const double w_star = w0 * (1 - m * g * r / M0);
  auto rr = run(winch_scene("[[0, 40000], [4.0, 0]]", 6.0, R"({ "type": "generalized_alpha", "dt": 2e-3 })"),
                {"w.speed", "load.velocity"});
  ASSERT_EQ(rr->error, "");
  EXPECT_NEAR(test::channel_value(*rr->sys, "w.speed", rr->t, rr->y)[0], w_star, 1e-4 * w_star);
  const double v_hook = w_star * r * (1 + m * g / 2e8);
  EXPECT_NEAR(test::channel_value(*rr->sys, "load.velocity", rr->t, rr->y)[2], v_hook, 1e-5 * v_hook);
}

// The brake: a regularised Coulomb brake B tanh(w / w_e) holding a hanging
// load against a free motor lets the drum creep where B tanh(w / w_e) =
// m g r: w = -w_e atanh(m g r / B) (paying out). Tolerance 1e-4: the
// approach has time constant (J + m r^2) w_e / (B (1 - (m g r / B)^2)), well
// under the 3 s run.
TEST(Winch, BrakeHoldsTheLoadAtItsRegularisedCreepSpeed) {
  std::string scene = winch_scene("0", 3.0, R"({ "type": "generalized_alpha", "dt": 2e-3 })");
  scene.replace(scene.find(R"("torque": 0)"), 11, R"("torque": 0, "brake_torque": 30000, "brake_velocity": 0.05)");
  auto r = run(scene, {"w.speed"});
  ASSERT_EQ(r->error, "");
  const double w = -0.05 * std::atanh(5000 * g * 0.4 / 30000);
  EXPECT_NEAR(test::channel_value(*r->sys, "w.speed", r->t, r->y)[0], w, 1e-4 * std::abs(w));
}

// A drum that turns more than 0.75 pi within one step cannot have its
// turns counted: the run stops (exit 3) and says so, instead of losing a
// turn. (60 rad/s for 0.05 s: 3 rad; rk4's linearised quaternion update
// turns the state by less, so the speed catches it, not the raw angle.)
TEST(Winch, TooLargeATurnPerStepStopsTheRun) {
  const std::string scene = R"({
    "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 20] } },
                { "name": "drum", "type": "rigid", "mass": 2000, "inertia": [300, 300, 500],
                  "position": [-5, 0, 20], "angular_velocity": [0, 0, 60] },
                { "name": "load", "type": "point_mass", "mass": 5000, "position": [0, 0, 0] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["drum", "ground.tip", "load"], "EA": 2e8, "length": 60 },
                { "name": "w", "type": "winch", "rope": "hoist", "joint": "hinge", "radius": 0.4 } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "drum", "axis": [0, 0, 1] } ],
    "analysis": [ { "type": "dynamic", "t_end": 1, "solver": { "type": "rk4", "dt": 0.05 } } ],
    "output": { "dt": 0.05 } })";
  auto r = run(scene, {});
  EXPECT_NE(r->error.find("within one step"), std::string::npos) << r->error;
}

// Bad winch entries: every problem at its pointer.
TEST(Winch, BadEntriesAreReportedAtTheirPointers) {
  const std::string e = test::compile_errors(R"({
    "bodies": [ { "name": "ground", "type": "ground" },
                { "name": "drum", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [0, 0, -1] } ],
    "forces": [ { "name": "w", "type": "winch", "rope": "hoist", "joint": "hinge", "radius": 0.4,
                  "torque": [[0, 1], [0, 2]] },
                { "name": "hoist", "type": "rope", "path": ["drum", "p"], "EA": 1e6 },
                { "name": "w2", "type": "winch", "rope": "hoist", "joint": "slide", "radius": 0.4 } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "drum" },
                { "name": "slide", "type": "prismatic", "body1": "ground", "body2": "p" } ] })");
  EXPECT_NE(e.find("/forces/0/torque/1/0"), std::string::npos) << e;
  EXPECT_NE(e.find("speeds of the torque-speed table must increase"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/0/rope"), std::string::npos) << e;
  EXPECT_NE(e.find("listed before this entry"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/2/joint"), std::string::npos) << e;
  EXPECT_NE(e.find("revolute"), std::string::npos) << e;
}

// The absorber in series with a rope: a load hangs from the absorber's
// sheave (on a vertical rail) by a rope; at equilibrium the absorber carries
// both weights, and its stroke is the characteristic's inverse at that force
// (the characteristic itself is checked against the seed in test_elements).
// Tolerance: the static residual (1e-6 of the weight, 0.14 N) over the
// softest slope (k = 7.8e4 N/m) is 2e-6 m.
TEST(Absorber, StaticStrokeIsTheInverseOfTheCharacteristic) {
  const AbsorberCharacteristic law(97500, 136500, 0.02, 0.52, 1.1);
  for (double m : {5000.0, 11000.0, 12500.0}) {
    const std::string scene = R"({
      "bodies": [ { "name": "ground", "type": "ground" },
                  { "name": "sheave", "type": "point_mass", "mass": 500, "position": [0, 0, -1] },
                  { "name": "load", "type": "point_mass", "mass": )" + std::to_string(m) + R"(, "position": [0, 0, -20] } ],
      "forces": [ { "name": "absorber", "type": "shock_absorber", "from": [0, 0, 0], "to": "sheave",
                    "S1": 97500, "S2": 136500, "delta1": 0.02, "delta2": 0.52, "a": 1.1 },
                  { "name": "rope", "type": "rope", "path": ["sheave", "load"], "EA": 4e7 } ],
      "joints": [ { "name": "rail", "type": "prismatic", "body1": "ground", "body2": "sheave" } ],
      "analysis": [ { "type": "static" } ] })";
    auto r = run(scene, {});
    ASSERT_EQ(r->error, "");
    const double S = (m + 500) * g;
    double lo = 0, hi = 2;  // the characteristic rises monotonically: bisect for law.force(x) = S
    for (int i = 0; i < 100; ++i) (law.force(0.5 * (lo + hi)) < S ? lo : hi) = 0.5 * (lo + hi);
    const double x = test::channel_value(*r->sys, "absorber.extension", r->t, r->y)[0];
    EXPECT_NEAR(test::channel_value(*r->sys, "absorber.tension", r->t, r->y)[0], S, 1e-5 * S) << m;
    EXPECT_NEAR(test::channel_value(*r->sys, "rope.tension", r->t, r->y)[0], m * g, 1e-5 * m * g) << m;
    EXPECT_NEAR(x, lo, 1e-5) << m;
  }
}

// Lift-off from a heaving deck: the load leaves the deck where the hoist's
// pull reaches its weight plus its inertia on the deck, n T = m (g + z''_deck),
// and a deck that rises faster than the hook catches it again (re-contact).
// Tolerance 1 % of m g: the pull changes by k v dt_out = 0.5 kN per output
// interval (1 ms), and the load on its contact spring (1e9 N/m, 35 % of
// critical damping) follows the deck's acceleration to within that.
TEST(LiftOff, LoadLeavesTheDeckWhenThePullExceedsWeightPlusInertiaAndLandsAgain) {
  const double m = 18000, A = 0.75, T = 6, w = 2 * M_PI / T;
  const std::string scene = R"({
    "parameters": { "A": 0.75, "T": 6, "v": 0.4 },
    "motions": { "heave": { "type": "harmonic", "heave": [ { "amplitude": "=A", "period": "=T" } ] },
                 "haul": { "type": "expr", "value": "0.1 - v*t", "rate": "-v", "acceleration": "0" } },
    "bodies": [ { "name": "ground", "type": "ground", "markers": { "tip": [0, 0, 30] } },
                { "name": "supply", "type": "kinematic", "motion": "heave" },
                { "name": "load", "type": "point_mass", "mass": 18000, "position": [0, 0, 0] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["ground.tip", "load"], "parts": [4], "EA": 4e7,
                  "damping": 1500, "payout": "haul" },
                { "name": "deck", "type": "contact", "body": "load", "points": [[0, 0, 0]],
                  "surface": { "body": "supply" }, "stiffness": 1e9, "damping": 3e6 } ],
    "analysis": [ { "type": "dynamic", "t_end": 8, "solver": { "type": "generalized_alpha", "dt": 5e-4 } } ],
    "output": { "dt": 0.001 } })";
  auto r = run(scene, {"hoist.tension", "deck.normal_force", "deck.points_in_contact"});
  ASSERT_EQ(r->error, "");
  const auto& N = r->log.v.at("deck.normal_force");
  const auto& Th = r->log.v.at("hoist.tension");
  const auto& pc = r->log.v.at("deck.points_in_contact");
  std::vector<std::size_t> lifts, landings;
  for (std::size_t i = 1; i < N.size(); ++i) {
    if (N[i - 1] > 0 && N[i] <= 0 && Th[i] > 0) lifts.push_back(i);
    if (N[i - 1] <= 0 && N[i] > 0 && pc[i] > 0 && !lifts.empty()) landings.push_back(i);
  }
  ASSERT_FALSE(lifts.empty()) << "the load never left the deck";
  ASSERT_FALSE(landings.empty()) << "the deck never caught the load again";
  // The first lift-off (later ones are bounces of a load that lands with a speed of its own).
  const double t = r->log.t[lifts.front()];
  const double a_deck = -A * w * w * std::sin(w * t);
  EXPECT_NEAR(4 * Th[lifts.front()], m * (g + a_deck), 0.01 * m * g) << "lift-off at t = " << t;
  EXPECT_GT(r->log.t[landings.front()], r->log.t[lifts.front()]);
}

// The shipped crane's statics (models/crane): the load rests on the deck with
// the hoist rope slack, and the slewing bearing carries the weight of every
// part of the crane above it (king, boom, drum, absorber sheave), for the
// rigid and the flexible boom. Tolerance: the static residual, 1e-6 of the weight.
TEST(CraneModel, StaticsCarryTheCraneOnItsBearingAndTheLoadOnTheDeck) {
  const std::string text = test::read_text(OFFDYN_SOURCE_DIR "/models/crane/crane.json");
  for (const char* c : {"LC-1", "LC-2-flexible"}) {
    Diagnostics diag;
    auto m = test::compile(text, diag, c);
    ASSERT_TRUE(m && diag.ok()) << diag.format("crane.json", SourceMap::build(text));
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    const StaticResult st = test::solve_static(*m, sys, y);
    ASSERT_TRUE(st.ok) << st.message;
    const double W = (35000 + 200 * 40 + 3000 + 600) * g;
    EXPECT_NEAR(test::channel_value(sys, "slewing.reaction", 0, y)[2], W, 1e-5 * W) << c;
    EXPECT_NEAR(test::channel_value(sys, "deck.normal_force", 0, y)[0], 18000 * g, 1e-5 * 18000 * g) << c;
    EXPECT_EQ(test::channel_value(sys, "hoist.tension", 0, y)[0], 0.0) << c;
  }
}

}  // namespace
}  // namespace offdyn
