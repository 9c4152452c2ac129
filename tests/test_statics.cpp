// The static solver: equilibria against hand statics, load stepping,
// staged displacements, and VERIFICATION.md V5 (a cantilever of N rigid
// finite elements: tip deflection and first natural frequency, converging
// as 1/N^2).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "engine/integrator.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

using test::solve_static;

// Cantilever along x, L = 10 m, EI = 1e6 N m^2, 100 kg/m, clamped at x = 0,
// in the seed's rigid finite element layout: N spring-damping elements at the
// midpoints (k + 1/2) L/N, rigid elements between them (the first half, at
// the clamp, is the ground itself; the last is half as long). Tip load P.
std::string cantilever(int N, double P) {
  const double L = 10, EI = 1e6, mu = 100, l = L / N;
  std::string bodies, forces;
  for (int k = 1; k <= N; ++k) {
    const double a = (k - 0.5) * l, b = k == N ? L : (k + 0.5) * l, len = b - a, m = mu * len;
    char s[512];
    std::snprintf(s, sizeof s, R"({ "name": "e%d", "type": "rigid", "mass": %.17g, "inertia": [%.17g, %.17g, %.17g],
        "position": [%.17g, 0, 0], "markers": { "tip": [%.17g, 0, 0] } })",
                  k, m, 1e-3 * m, m * len * len / 12, m * len * len / 12, (a + b) / 2, len / 2);
    bodies += (k > 1 ? ", " : "") + std::string(s);
    std::snprintf(s, sizeof s, R"({ "name": "sde%d", "type": "bushing", "body1": "%s", "body2": "e%d", "at": [%.17g, 0, 0],
        "stiffness": [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g] })",
                  k, k == 1 ? "ground" : ("e" + std::to_string(k - 1)).c_str(), k, a, 1e9 / l, 1e10 / l, 1e10 / l,
                  EI / l, EI / l, EI / l);
    forces += (k > 1 ? ", " : "") + std::string(s);
  }
  char tip[256];
  std::snprintf(tip, sizeof tip, R"(, { "name": "P", "type": "external", "body": "e%d", "point": [%.17g, 0, 0], "force": [0, 0, %.17g] })",
                N, (N == 1 ? L - 0.5 * l : 0.25 * l), -P);
  return R"({ "gravity": [0, 0, 0], "bodies": [ )" + bodies + " ], \"forces\": [ " + forces + tip +
         R"( ], "analysis": [ { "type": "static" } ] })";
}

double tip_deflection(int N, double P) {
  auto m = test::compile_ok(cantilever(N, P));
  if (!m) return NAN;
  System sys(*m);
  auto y = sys.initial_state();
  const StaticResult r = solve_static(*m, sys, y);
  EXPECT_TRUE(r.ok) << r.message;
  // z of the tip: the last element's "tip" marker.
  const BodyDef& b = m->bodies.back();
  const double* s = y.data() + b.state_offset;
  const Quat q(s[3], s[4], s[5], s[6]);
  return (Vec3(s[0], s[1], s[2]) + q.toRotationMatrix() * b.markers.at("tip")).z();
}

// First natural frequency from the linearised system K phi = w^2 M phi at rest.
double first_frequency(int N) {
  auto m = test::compile_ok(cantilever(N, 0));
  System sys(*m);
  const auto y0 = sys.initial_state();
  const int n = sys.velocity_size();
  std::vector<double> f0(n), f1(n);
  sys.static_forces(0, y0.data(), f0.data());
  Eigen::MatrixXd K(n, n), M = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    auto y = y0;
    const double h = 1e-7;
    // Perturb velocity coordinate j: a translation, or a small rotation in body axes.
    for (std::size_t i = 1; i < m->bodies.size(); ++i) {
      const BodyDef& b = m->bodies[i];
      const int o = sys.velocity_offset(int(i));
      if (j < o || j >= o + 6) continue;
      double* s = y.data() + b.state_offset;
      if (j - o < 3) s[j - o] += h;
      else {
        Vec3 th = Vec3::Zero();
        th[j - o - 3] = h;
        const Quat q = Quat(s[3], s[4], s[5], s[6]) * Quat(Eigen::AngleAxisd(h, th / h));
        s[3] = q.w(), s[4] = q.x(), s[5] = q.y(), s[6] = q.z();
      }
      M.block(o, o, 3, 3) = b.mass * Mat3::Identity();
      M.block(o + 3, o + 3, 3, 3) = b.inertia;
    }
    sys.static_forces(0, y.data(), f1.data());
    for (int i = 0; i < n; ++i) K(i, j) = -(f1[i] - f0[i]) / h;
  }
  K = 0.5 * (K + K.transpose());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  return std::sqrt(es.eigenvalues()[0]) / (2 * M_PI);
}

}  // namespace

TEST(Static, PinnedBodyOnASpringBalancesMoments) {
  auto m = test::compile_ok(R"({
    "bodies": [ { "name": "b", "type": "rigid", "mass": 10, "inertia": [1, 1, 1], "position": [0.5, 0, -1] } ],
    "joints": [ { "name": "pin", "type": "spherical", "body1": "ground", "body2": "b", "at": [0, 0, 0] } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": [3, 0, 0], "to": "b", "stiffness": 100, "free_length": 2 } ],
    "analysis": [ { "type": "static", "load_steps": 3 } ] })");
  System sys(*m);
  auto y = sys.initial_state();
  const StaticResult r = solve_static(*m, sys, y);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.load_steps, 3);
  const Vec3 x(y[0], y[1], y[2]);
  EXPECT_NEAR(x.norm(), std::sqrt(1.25), 1e-10);  // stays on the pin's sphere
  const Vec3 F(test::channel_value(sys, "k.force", 0, y).data());
  const Vec3 W(0, 0, -98.1), R(test::channel_value(sys, "pin.reaction", 0, y).data());
  // The solver stops at a residual of 1e-6 of the weight (98.1 N): balance to that.
  EXPECT_NEAR((F + W + R).norm(), 0, 1e-4);        // forces balance
  EXPECT_NEAR(x.cross(F + W).norm(), 0, 1e-4);     // moments about the pin balance
}

TEST(Static, NewtonStartsFromASlackRope) {
  // A rigid body hung on a rope that starts exactly at its unstretched length:
  // the Jacobian has no stiffness there (a one-sided kink, zero pendulum
  // stiffness), so a plain Newton step is zero. The damped step must get it
  // going, without falling back to dynamic relaxation; extension = m g L / EA.
  auto m = test::compile_ok(R"({
    "bodies": [ { "name": "b", "type": "rigid", "mass": 6000, "shape": { "box": [2, 2, 2] }, "position": [0, 0, -11] } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[0, 0, 0], { "body": "b", "point": [0, 0, 1] }], "EA": 1e8 } ],
    "analysis": [ { "type": "static" } ] })");
  System sys(*m);
  auto y = sys.initial_state();
  const StaticResult r = solve_static(*m, sys, y);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(r.relaxed);
  EXPECT_LE(r.iterations, 10);
  // Newton's tolerance is 1e-6 of the weight on a spring EA/L = 1e7 N/m.
  EXPECT_NEAR(test::channel_value(sys, "r.extension", 0, y)[0], 6000 * 9.81 * 10 / 1e8, 1e-9);
}

TEST(Static, StagedDisplacementMovesThePoint) {
  auto m = test::compile_ok(R"({
    "motions": { "move": { "type": "expr", "value": "2*t" }, "still": { "type": "expr", "value": "0" } },
    "bodies": [ { "name": "top", "type": "point_mass", "mass": 1, "position": [0, 0, 0] },
                { "name": "m", "type": "point_mass", "mass": 5, "position": [0, 0, -1] } ],
    "joints": [ { "name": "Hx", "type": "prescribed_point", "point": "top", "axis": [1, 0, 0], "motion": "move" },
                { "name": "Hy", "type": "prescribed_point", "point": "top", "axis": [0, 1, 0], "motion": "still" },
                { "name": "Hz", "type": "prescribed_point", "point": "top", "axis": [0, 0, 1], "motion": "still" } ],
    "forces": [ { "name": "k", "type": "spring_damper", "from": "top", "to": "m", "stiffness": 1000, "free_length": 1 } ],
    "analysis": [ { "type": "static", "load_steps": 4, "time": 1 } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  auto y = sys.initial_state();
  double t = 0;
  const StaticResult r = m->stages[0].static_solver->solve(sys, y, t);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_DOUBLE_EQ(t, 1.0);
  EXPECT_NEAR(y[0], 2.0, 1e-10);                       // top moved to x = 2
  EXPECT_NEAR(y[6 + 0], 2.0, 1e-8);                    // the mass hangs below it
  EXPECT_NEAR(y[6 + 2], -1 - 5 * 9.81 / 1000, 1e-8);   // stretched by m g / k
  EXPECT_NEAR(test::channel_value(sys, "Hz.reaction", t, y)[0], 6 * 9.81, 1e-6);  // carries both weights
}

TEST(V5_Cantilever, TipDeflectionConvergesAsOneOverNSquared) {
  const double P = 10, ref = P * 1000 / (3 * 1e6);  // P L^3 / (3 E I)
  double prev_err = 0;
  for (int N : {4, 8, 16}) {
    const double d = -tip_deflection(N, P);
    const double err = (ref - d) / ref;
    std::printf("[V5] N = %2d: tip deflection %.9e m, PL^3/3EI = %.9e, relative error %.3e (1/(4N^2) = %.3e)\n", N, d,
                ref, err, 1.0 / (4 * N * N));
    // The midpoint RFE layout gives exactly (1 - 1/(4 N^2)) P L^3/(3EI) for rigid
    // shear; shear springs (GA = 1e10 N) add 3e-6, the static tolerance
    // (1e-6 of P, against springs of 1e10 N/m) and geometric stiffening less.
    EXPECT_NEAR(err, 1.0 / (4 * N * N), 2e-5);
    if (prev_err > 0) {
      EXPECT_NEAR(prev_err / err, 4.0, 0.1);
    }
    prev_err = err;
  }
}

TEST(V5_Cantilever, FirstFrequencyConverges) {
  const double ref = 1.8751 * 1.8751 / (2 * M_PI) * std::sqrt(1e6 / (100 * 1e4));
  double prev = 0;
  for (int N : {4, 8, 16, 32}) {
    const double f = first_frequency(N);
    const double err = std::abs(f - ref) / ref;
    std::printf("[V5] N = %2d: first frequency %.6f Hz, reference %.6f Hz, relative error %.3e\n", N, f, ref, err);
    if (prev > 0) {
      EXPECT_GT(prev / err, 3.0) << "error must fall about 4x per doubling (1/N^2)";
    }
    prev = err;
  }
  EXPECT_LT(prev, 2e-3);
}

namespace offdyn {
namespace {
// A scene whose bodies are all kinematic has nothing to solve: its static
// stage is its own equilibrium (it used to read the largest of no residuals).
TEST(Statics, ASceneWithoutDynamicBodiesIsItsOwnEquilibrium) {
  auto m = test::compile_ok(R"({ "motions": { "m": { "type": "harmonic", "heave": [ { "amplitude": 1, "period": 5 } ] } },
    "bodies": [ { "name": "deck", "type": "kinematic", "motion": "m" } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 0.1 } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  EXPECT_EQ(test::run_stages(*m, sys, y, t), "");
}
}  // namespace
}  // namespace offdyn
