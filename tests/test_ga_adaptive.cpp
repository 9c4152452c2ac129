// generalized_alpha with `adaptive`: the error-controlled step size against
// analytic references (the V2 pendulum, an elastic bounce, a spherical
// pendulum's invariants). The fixed-step solver is covered, unchanged, by
// test_joints, test_solvers and the rest.
#include <cmath>
#include <cstdio>

#include "engine/compare.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

std::string ga(const std::string& extra) {
  return R"({ "type": "generalized_alpha", "adaptive": true, "dt": 1e-3, "rho_inf": 1.0, )" + extra + " }";
}

struct PendulumRun {
  double error = 0;  // largest |x| of the bob at the bottom crossings, m
  double phi = 0;    // largest |Phi| at the outputs
  SolverStats stats;
};

// Three periods sampled every T/4: by symmetry the bob passes the bottom
// (x = 0) at odd multiples of T/4, where it moves fastest, so |x| there is
// the phase error times the speed.
PendulumRun run_pendulum(double theta0, const std::string& solver) {
  const double T = test::pendulum_period(theta0);
  auto m = test::compile_ok(test::pendulum(theta0, solver, 3 * T));
  PendulumRun out;
  if (!m) return out;
  const auto r = test::integrate(*m, T / 4);
  EXPECT_TRUE(r.result.ok) << r.result.message;
  EXPECT_EQ(r.rec.t.size(), 13u);
  System sys(*m);
  for (std::size_t i = 0; i < r.rec.t.size(); ++i) {
    if (i % 2) out.error = std::max(out.error, std::abs(r.rec.y[i][0]));
    out.phi = std::max(out.phi, sys.constraint_residual(r.rec.t[i], r.rec.y[i].data()).first);
  }
  out.stats = r.stats;
  return out;
}

}  // namespace

TEST(GaAdaptive, PendulumErrorFallsWithTheTolerance) {
  // The scale of the error norm is rtol h V, V the largest RMS speed so far
  // (~2 m/s over the bob's 6 coordinates), so a step may err by ~rtol of
  // the distance covered in it: the global phase error is of the order of
  // rtol times the path (3 periods of 4 L theta0 = 8.4 m: 25 m; measured
  // 1.3 to 1.7 times that, checked at 4) and proportional to rtol. 100
  // times smaller rtol: ~100 times smaller error; the check asks for 30
  // (hysteresis lets the step sit 1.05 to 1.6 times below the one that
  // would just pass, and the estimate is asymptotic). Steps: local error ~h^3 against a scale ~h, so
  // h ~ rtol^(1/2) and 100 times smaller rtol takes ~10 times more steps;
  // the check asks for 6. Newton at 1e-8 as in V2, so that its tolerance
  // does not show at rtol 1e-5. The pendulum is equally hard everywhere:
  // fixed steps of the same mean length do as well (printed), the point is
  // that the tolerance sets the error.
  std::vector<PendulumRun> runs;
  const double path = 3 * 4 * 2.0 * M_PI / 3;
  for (const double rtol : {1e-3, 1e-4, 1e-5}) {
    char opts[128];
    std::snprintf(opts, sizeof opts, R"("atol": 1e-9, "newton_tolerance": 1e-8, "rtol": %g)", rtol);
    runs.push_back(run_pendulum(60, ga(opts)));
    const PendulumRun& p = runs.back();
    std::printf("[GA adaptive] pendulum 60 deg, rtol %g: |x| at the bottom %.2e m (%.2f rtol x path), %ld steps, "
                "%ld rejected, %ld matrices, %ld evaluations, max |Phi| %.1e\n",
                rtol, p.error, p.error / (rtol * path), p.stats.steps, p.stats.rejected_steps, p.stats.jacobians,
                p.stats.rhs_evaluations, p.phi);
    // Fixed steps of the same mean length: the matrices they need (Newton
    // rebuilds when the pendulum has turned since the last) and their error.
    char fixed[160];
    std::snprintf(fixed, sizeof fixed, R"({ "type": "generalized_alpha", "dt": %.17g, "rho_inf": 1.0, "newton_tolerance": 1e-8 })",
                  3 * test::pendulum_period(60) / p.stats.steps);
    const PendulumRun f = run_pendulum(60, fixed);
    std::printf("[GA adaptive]   fixed dt %.2e: |x| at the bottom %.2e m, %ld steps, %ld matrices, %ld evaluations\n",
                3 * test::pendulum_period(60) / p.stats.steps, f.error, f.stats.steps, f.stats.jacobians, f.stats.rhs_evaluations);
    EXPECT_LT(p.phi, 1e-8);
    EXPECT_LT(p.error, 4 * rtol * path);
    // Hysteresis: the step control adds less than a matrix per 5 steps.
    EXPECT_LT(p.stats.jacobians - f.stats.jacobians, p.stats.steps / 5);
  }
  EXPECT_LT(runs[2].error * 30, runs[0].error);
  EXPECT_LT(runs[1].error, runs[0].error);
  EXPECT_LT(runs[2].error, runs[1].error);
  EXPECT_GT(runs[1].stats.steps, runs[0].stats.steps);
  EXPECT_GT(runs[2].stats.steps, 6 * runs[0].stats.steps);
}

namespace {

// A point mass dropped from H = 0.1 m onto an undamped contact of k = 1e6
// N/m (contact ~ pi sqrt(m/k) = 3.1 ms long), sampled until it has risen
// again for 0.1 s. Elastic: the energy m g z + m v^2/2 after the bounce is
// the m g H it started with.
std::string bounce(const std::string& solver) {
  return R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 1, "position": [0, 0, 0.1] } ],
    "forces": [ { "name": "floor", "type": "contact", "body": "m", "points": [[0, 0, 0]],
                  "surface": { "body": "ground" }, "stiffness": 1e6 } ],
    "analysis": [ { "type": "dynamic", "t_end": 0.25, "solver": )" +
         solver + " } ] }";
}

struct BounceRun {
  double energy_error = 0;  // relative, after the bounce
  SolverStats stats;
};

BounceRun run_bounce(const std::string& solver) {
  auto m = test::compile_ok(bounce(solver));
  BounceRun out;
  if (!m) return out;
  const auto r = test::integrate(*m, 0.05);
  EXPECT_TRUE(r.result.ok) << r.result.message;
  const auto& y = r.rec.y.back();  // point mass: x y z vx vy vz
  EXPECT_GT(y[2], 0.01);           // in flight again
  EXPECT_GT(y[5], 0);              // going up
  const double E0 = 9.81 * 0.1, E = 9.81 * y[2] + 0.5 * y[5] * y[5];
  out.energy_error = std::abs(E - E0) / E0;
  out.stats = r.stats;
  return out;
}

}  // namespace

TEST(GaAdaptive, ResolvesAStiffBounce) {
  // Fixed 10 ms steps (3 per contact... none inside it) do not resolve the
  // contact; the same first step with adaptive control cuts it to a small
  // fraction of the contact time and rejects steps at the impact.
  const BounceRun fixed = run_bounce(R"({ "type": "generalized_alpha", "dt": 0.01, "rho_inf": 1.0 })");
  const BounceRun adapt = run_bounce(ga(R"("dt": 0.01, "rtol": 1e-4, "atol": 1e-8, "newton_tolerance": 1e-10)"));
  std::printf("[GA adaptive] bounce: energy error fixed dt 10 ms %.2e (%ld steps), adaptive rtol 1e-4 %.2e "
              "(%ld steps, %ld rejected, %ld matrices)\n",
              fixed.energy_error, fixed.stats.steps, adapt.energy_error, adapt.stats.steps,
              adapt.stats.rejected_steps, adapt.stats.jacobians);
  EXPECT_GT(fixed.energy_error, 0.05);
  EXPECT_GT(adapt.stats.rejected_steps, 0);
  // Flight alone needs no step control at all (constant gravity: the update
  // is exact), so the steps above the 25 of fixed 10 ms are the contact's.
  EXPECT_GT(adapt.stats.steps, 25 + 20);
  // Error budget: the steps in contact may each err by rtol h V (V = the
  // impact speed 1.4 m/s), rtol V tau = 4.4e-7 m over the tau = 3.1 ms of
  // contact, worth k x_max 4.4e-7 = 6e-4 J (x_max = 1.4 mm) of the 0.98 J:
  // ~6e-4 relative (measured 1.7e-4), checked at 3 times that.
  EXPECT_LT(adapt.energy_error, 2e-3);
}

namespace {

// A spherical pendulum: the bob of the V2 pendulum on a spherical joint,
// released at 80 deg with a sideways speed, so it sweeps a 3-D path whose
// speed varies by a factor ~3.
std::string spherical(const std::string& solver, double t_end) {
  const double L = 2, th = 80 * M_PI / 180, V = 2.5;
  char s[1536];
  std::snprintf(s, sizeof s, R"JSON({
    "bodies": [ { "name": "bob", "type": "rigid", "mass": 1, "inertia": [0.01, 0.01, 0.01],
                  "position": [%.17g, 0, %.17g], "velocity": [0, %.17g, 0],
                  "angular_velocity": [%.17g, 0, %.17g] } ],
    "joints": [ { "name": "ball", "type": "spherical", "body1": "ground", "body2": "bob", "at": [0, 0, 0] } ],
    "analysis": [ { "type": "dynamic", "t_end": %g, "solver": %s } ] })JSON",
                L * std::sin(th), -L * std::cos(th), V, V / L * std::cos(th), V / L * std::sin(th), t_end,
                solver.c_str());
  return s;
}

double bob_energy(const std::vector<double>& y) {  // rigid body: r q(4) v w
  const double v2 = y[7] * y[7] + y[8] * y[8] + y[9] * y[9], w2 = y[10] * y[10] + y[11] * y[11] + y[12] * y[12];
  return 0.5 * v2 + 0.5 * 0.01 * w2 + 9.81 * y[2];
}

}  // namespace

TEST(GaAdaptive, SphericalPendulumKeepsItsJointAndEnergy) {
  // Multipliers and the velocity projection with a step that changes: the
  // joint must hold to the fixed-step bounds (|Phi|, |Phi'| < 1e-8, V4) and
  // the energy, which rho_inf = 1 and the projection change only at the
  // local error, to ~rtol of the motion.
  auto m = test::compile_ok(spherical(ga(R"("rtol": 1e-5, "atol": 1e-9, "newton_tolerance": 1e-8)"), 20));
  ASSERT_TRUE(m);
  const auto r = test::integrate(*m, 0.1);
  ASSERT_TRUE(r.result.ok) << r.result.message;
  System sys(*m);
  double phi = 0, phidot = 0, dE = 0, zmin = 0, ymax = 0;
  const double E0 = bob_energy(r.rec.y[0]);
  for (std::size_t i = 0; i < r.rec.t.size(); ++i) {
    const auto [p, pd] = sys.constraint_residual(r.rec.t[i], r.rec.y[i].data());
    phi = std::max(phi, p), phidot = std::max(phidot, pd);
    dE = std::max(dE, std::abs(bob_energy(r.rec.y[i]) - E0) / 9.81 / 2);  // in m of height over L
    zmin = std::min(zmin, r.rec.y[i][2]), ymax = std::max(ymax, std::abs(r.rec.y[i][1]));
  }
  std::printf("[GA adaptive] spherical pendulum 20 s, rtol 1e-5: max |Phi| %.1e, |Phi'| %.1e, energy error %.1e "
              "of m g L, %ld steps, %ld rejected, %ld matrices\n",
              phi, phidot, dE, r.stats.steps, r.stats.rejected_steps, r.stats.jacobians);
  EXPECT_LT(zmin, -1.5);  // it swings low
  EXPECT_GT(ymax, 0.5);   // and sideways
  EXPECT_LT(phi, 1e-8);
  EXPECT_LT(phidot, 1e-8);
  EXPECT_LT(dE, 1e-3);
  EXPECT_LT(r.stats.jacobians, r.stats.steps / 4);
}

TEST(GaAdaptive, StepsGrowToTheOutputInterval) {
  // A free fall has no position error for the method (a constant
  // acceleration is integrated exactly), so the step grows from dt = 1 ms
  // until only the output interval (1 s) limits it. Once there, each
  // further second takes one step: 10 more seconds, 10 more steps. (Before
  // the growth limit was taken from the working step, a step split to land
  // on an output time capped the growth, and the step stayed at 0.5 s.)
  auto steps = [](double t_end) {
    char s[600];
    std::snprintf(s, sizeof s, R"JSON({ "bodies": [ { "name": "p", "type": "point_mass", "mass": 1 } ],
      "analysis": [ { "type": "dynamic", "t_end": %g,
                      "solver": { "type": "generalized_alpha", "adaptive": true, "dt": 0.001 } } ],
      "output": { "dt": 1.0 } })JSON", t_end);
    auto m = test::compile_ok(s);
    const auto r = test::integrate(*m, 1.0);
    EXPECT_TRUE(r.result.ok) << r.result.message;
    return r.stats.steps;
  };
  const long s10 = steps(10), s20 = steps(20);
  EXPECT_EQ(s20 - s10, 10) << s10 << " and " << s20 << " steps";
  EXPECT_LT(s10, 30);
}

TEST(GaAdaptive, FailsBelowMinStep) {
  // The bounce with min_step far above what the contact needs: the run
  // stops with the time and step in the message (the runner's exit 3).
  auto m = test::compile_ok(bounce(ga(R"("dt": 0.01, "rtol": 1e-6, "atol": 1e-10, "min_step": 1e-3)")));
  ASSERT_TRUE(m);
  const auto r = test::integrate(*m, 0.05);
  EXPECT_FALSE(r.result.ok);
  EXPECT_NE(r.result.message.find("min_step"), std::string::npos) << r.result.message;
  EXPECT_NE(r.result.message.find("t = "), std::string::npos) << r.result.message;
  EXPECT_GT(r.result.t_stop, 0.1);  // the fall itself is fine
  EXPECT_LT(r.result.t_stop, 0.2);
  std::printf("[GA adaptive] min_step 1e-3: %s\n", r.result.message.c_str());
}

TEST(GaAdaptive, CompareParsesTheSwitch) {
  // `offdyn compare --solvers generalized_alpha:adaptive=true:rtol=1e-4`.
  SolverSpec spec;
  Diagnostics diag;
  ASSERT_TRUE(parse_solver_spec("generalized_alpha:adaptive=true:rtol=1e-4", spec, diag));
  ASSERT_EQ(spec.settings.size(), 2u);
  EXPECT_EQ(spec.settings[0].second, json(true));
  EXPECT_EQ(spec.settings[1].second, json(1e-4));
  EXPECT_EQ(spec.label(), "generalized_alpha:adaptive=true:rtol=0.0001");
  // A word is a choice's value (jacobian=fd); whether the solver takes it is
  // the scene's check (a word for the switch `adaptive` is an exit-2 error there).
  SolverSpec words;
  ASSERT_TRUE(parse_solver_spec("generalized_alpha:jacobian=fd:adaptive=yes", words, diag));
  EXPECT_EQ(words.settings[0].second, json("fd"));
  EXPECT_EQ(words.label(), "generalized_alpha:jacobian=fd:adaptive=yes");
  SolverSpec bad;
  EXPECT_FALSE(parse_solver_spec("generalized_alpha:adaptive", bad, diag));
  EXPECT_FALSE(parse_solver_spec("generalized_alpha:=1", bad, diag));
  EXPECT_FALSE(parse_solver_spec("generalized_alpha:dt=", bad, diag));
}
