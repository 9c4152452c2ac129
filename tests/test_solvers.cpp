// Integrator properties on problems with closed-form solutions: order of
// convergence, dense output accuracy, step statistics, divergence detection.
#include <cmath>
#include <cstdio>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

// Undamped oscillator x'' = -w^2 x, w = 2 pi, x(0) = 1: x(t) = cos(2 pi t).
std::string oscillator(const std::string& solver, double t_end = 1.0) {
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 1, "position": [1, 0, 0] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [0, 0, 0], "to": "m",
                  "stiffness": "=4*pi^2", "free_length": 0, "acts": "tension" } ],
    "analysis": [ { "type": "dynamic", "t_end": )" + std::to_string(t_end) + R"(, "solver": )" + solver + " } ] }";
}

double max_error(const test::RunOutcome& r) {
  double e = 0;
  for (std::size_t i = 0; i < r.rec.t.size(); ++i)
    e = std::max(e, std::abs(r.rec.y[i][0] - std::cos(2 * M_PI * r.rec.t[i])));
  return e;
}

}  // namespace

TEST(Rk4, FourthOrderConvergence) {
  // Global error of RK4 scales as dt^4: halving dt divides it by ~16.
  auto m1 = test::compile_ok(oscillator(R"({ "type": "rk4", "dt": 0.02 })"));
  auto m2 = test::compile_ok(oscillator(R"({ "type": "rk4", "dt": 0.01 })"));
  const double e1 = max_error(test::integrate(*m1, 0.1)), e2 = max_error(test::integrate(*m2, 0.1));
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.15) << e1 << " " << e2;
}

TEST(Rk4, StepsAndEvaluationsAreCounted) {
  auto m = test::compile_ok(oscillator(R"({ "type": "rk4", "dt": 0.01 })"));
  const auto r = test::integrate(*m, 0.03);  // output interval not a multiple of dt: steps shrink to fit
  EXPECT_TRUE(r.result.ok);
  EXPECT_EQ(r.rec.t.size(), 35u);  // 0, 0.03, ..., 0.99, 1.0
  EXPECT_EQ(r.stats.steps, 33 * 3 + 1);
  EXPECT_EQ(r.stats.rhs_evaluations, 4 * r.stats.steps);
  EXPECT_DOUBLE_EQ(r.rec.t.back(), 1.0);
}

TEST(Dopri5, MeetsToleranceAndDenseOutputIsAccurate) {
  for (double rtol : {1e-5, 1e-8, 1e-11}) {
    char solver[128];
    std::snprintf(solver, sizeof solver, R"({ "type": "dopri5", "rtol": %g, "atol": %g })", rtol, rtol);
    auto m = test::compile_ok(oscillator(solver, 5.0));
    ASSERT_TRUE(m);
    const auto r = test::integrate(*m, 0.013);  // many outputs fall between steps
    ASSERT_TRUE(r.result.ok);
    // Error per unit time stays within a few hundred times the tolerance
    // over 5 periods (local control; the 4th-order dense output adds no more).
    EXPECT_LT(max_error(r), 500 * rtol) << "rtol " << rtol;
    EXPECT_GT(r.stats.steps, 0);
  }
}

TEST(Dopri5, FewerStepsThanFixedStepForTheSameAccuracy) {
  auto m = test::compile_ok(oscillator(R"({ "type": "dopri5", "rtol": 1e-8, "atol": 1e-8 })", 5.0));
  const auto r = test::integrate(*m, 0.1);
  EXPECT_LT(r.stats.steps, 2000);
  EXPECT_LT(max_error(r), 1e-5);
}

TEST(Divergence, UnstableStepStopsWithBodyNamed) {
  // rk4 is unstable for w*dt > 2.83: w = 1e4, dt = 3e-4 gives 3 (growth 1.5 per step).
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "fast", "type": "point_mass", "mass": 1, "position": [1, 0, 0] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [0, 0, 0], "to": "fast",
                  "stiffness": 1e8, "free_length": 0, "acts": "tension" } ],
    "analysis": [ { "type": "dynamic", "t_end": 10, "solver": { "type": "rk4", "dt": 3e-4 } } ] })");
  const auto r = test::integrate(*m, 0.003);
  EXPECT_FALSE(r.result.ok);
  EXPECT_NE(r.result.message.find("body 'fast'"), std::string::npos) << r.result.message;
  EXPECT_NE(r.result.message.find("diverged at t ="), std::string::npos);
  EXPECT_LT(r.result.t_stop, 1.0);
  EXPECT_GT(r.rec.t.size(), 1u);  // what came before is kept
}

TEST(Quaternion, NormStaysOneAfterProjection) {
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "top", "type": "rigid", "mass": 1, "inertia": [1, 2, 3], "angular_velocity": [3, 0.1, 7] } ],
    "analysis": [ { "type": "dynamic", "t_end": 20, "solver": { "type": "rk4", "dt": 0.01 } } ] })");
  const auto r = test::integrate(*m, 1.0);
  for (const auto& y : r.rec.y)
    EXPECT_NEAR(std::sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]), 1.0, 1e-14);
}

#include "engine/stability.hpp"

TEST(StabilityAdvice, FastestSpringIsNamed) {
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "point_mass", "mass": 4, "position": [1, 0, 0] },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [0.5, 1, 1], "position": [2, 0, 0] } ],
    "forces": [ { "name": "soft", "type": "spring_damper", "from": [0, 0, 0], "to": "a", "stiffness": 100 },
                { "name": "stiff", "type": "spring_damper", "from": "a", "to": "b", "stiffness": 8e4 },
                { "name": "twist", "type": "bushing", "body1": "ground", "body2": "b", "stiffness": [0, 0, 0, 50, 0, 0] },
                { "name": "viscous", "type": "spring_damper", "from": [0, 0, 0], "to": "b", "stiffness": 0, "damping": 500 } ] })");
  const auto limits = stability_limits(*m);
  ASSERT_EQ(limits.size(), 4u);
  // Reduced mass 4*1/5 = 0.8 kg: omega = sqrt(8e4/0.8) = 316.2; damping c/m = 500 (overdamped dashpot).
  EXPECT_EQ(limits[0].element, "viscous");
  EXPECT_NEAR(limits[0].lambda, 500, 1e-9);
  EXPECT_EQ(limits[1].element, "stiff");
  EXPECT_NEAR(limits[1].lambda, std::sqrt(1e5), 1e-9);
  EXPECT_NEAR(limits[2].lambda, 10, 1e-12);  // twist: sqrt(50 / 0.5)
  EXPECT_NEAR(limits[3].lambda, 5, 1e-12);   // soft: sqrt(100 / 4)
}

TEST(Idas, StopsAtSwitchesAndGetsTheSnapLoad) {
  // The snap-load scene (V7) with idas: the rope going taut and the load
  // leaving the deck are kinks that root finding must locate.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "motions": { "haul": { "type": "expr", "value": "-0.5*t", "rate": "-0.5" } },
    "bodies": [ { "name": "tip", "type": "ground", "position": [0, 0, 999.9] },
                { "name": "load", "type": "point_mass", "mass": 1e4, "position": [0, 0, -9.81e-6] } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": ["tip", "load"], "EA": 5e9, "length": 1000, "payout": "haul" },
                { "name": "deck", "type": "contact", "body": "load", "points": [[0, 0, 0]], "surface": { "body": "ground" },
                  "stiffness": 1e10 } ],
    "analysis": [ { "type": "dynamic", "t_end": 0.6, "solver": { "type": "idas", "rtol": 1e-9, "atol": 1e-11 } } ] })");
  ASSERT_TRUE(m);
  const auto run = test::integrate(*m, 1e-4);
  ASSERT_TRUE(run.result.ok) << run.result.message;
  const auto& rec = run.rec;
  System sys(*m);  // for the channel values
  EXPECT_GE(run.stats.switch_events, 2);  // taut at t = 0.2 s, lift-off at ~0.22 s
  double peak = 0, t_peak = 0;
  for (std::size_t i = 0; i < rec.t.size(); ++i) {
    const double T = test::channel_value(sys, "hoist.tension", rec.t[i], rec.y[i])[0];
    if (T > peak) peak = T, t_peak = rec.t[i];
  }
  const double ref = 1e4 * 9.81 + 0.5 * std::sqrt(5e9 / (1000 - 0.5 * t_peak) * 1e4);
  // Same budget as V7 with rk4 (deck compliance, stiffness change).
  EXPECT_NEAR(peak / ref, 1.0, 2e-3) << "switch events " << run.stats.switch_events;
}

TEST(GeneralizedAlpha, NewtonFollowsAContactThatIsMadeAndLost) {
  // A mass dropped 5 cm onto a plane whose stiffness is beyond the free
  // flight's iteration matrix (k beta h^2 / m = 3: the first step's matrix
  // diverges, rate ~3, once the point penetrates), bouncing to rest. The
  // matrix must be rebuilt when the contact closes or opens.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 1, "position": [0, 0, 0.05] } ],
    "forces": [ { "name": "floor", "type": "contact", "body": "m", "points": [[0, 0, 0]],
                  "surface": { "body": "ground" }, "stiffness": 1e5, "damping": 316 } ],
    "analysis": [ { "type": "dynamic", "t_end": 2, "solver": { "type": "generalized_alpha", "dt": 0.01, "rho_inf": 0.5 } } ] })");
  ASSERT_TRUE(m);
  const auto run = test::integrate(*m, 0.1);
  ASSERT_TRUE(run.result.ok) << run.result.message;
  EXPECT_GT(run.stats.jacobians, 1);
  // At rest on the spring: z = -m g / k (the damping, half of critical, and
  // rho_inf = 0.5 for a contact shorter than two steps have stopped the
  // bounce long before t = 2 s); Newton's tolerance is 1e-6.
  EXPECT_NEAR(run.rec.y.back()[2], -9.81e-5, 1e-3 * 9.81e-5);
}
