// The `beam` assembly (corotational Euler-Bernoulli finite elements, issue
// 16) against closed forms: a cantilever's tip deflection under a tip load
// (P L^3 / (3 EI), which the cubic Hermite element gives exactly at the
// nodes for any N) and under its weight (lumped nodal loads: second order),
// its first three bending frequencies (beta_n L = 1.8751, 4.6941, 7.8548,
// lumped mass: second order), the elastica of a cantilever under a large
// tip load (P L^2 / EI up to 10, shooting method here and Mattiasson's
// table), a quarter ring under an end load in and out of its plane
// (Castigliano), the analytic Jacobian, and its input errors.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

using test::solve_static;

// A body's origin after the state y.
Vec3 position(const Model& m, const std::vector<double>& y, const std::string& body) {
  const BodyDef& b = m.bodies[m.body_index.at(body)];
  return Vec3(y[b.state_offset], y[b.state_offset + 1], y[b.state_offset + 2]);
}

// A clamped cantilever along x from the origin: the scene text.
std::string cantilever(int N, double L, const std::string& section, const std::string& force, double g,
                       const std::string& analysis = R"({ "type": "static" })", const std::string& motions = "") {
  char buf[4096];
  std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, %.17g], %s
    "assemblies": [ { "name": "b", "type": "beam", "elements": %d, "from": [0, 0, 0], "to": [%.17g, 0, 0],
      "section": %s %s, "buoyancy": false, "ends": { "first": { "joint": "fixed" } } } ],
    "forces": [ %s ],
    "analysis": [ %s ] })JSON",
                -g, motions.c_str(), N, L, section.c_str(), "", force.c_str(), analysis.c_str());
  return buf;
}

struct Solved {
  std::unique_ptr<Model> m;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  StaticResult r;
};
Solved solve(const std::string& scene) {
  Solved s;
  s.m = test::compile_ok(scene);
  if (!s.m) return s;
  s.sys = std::make_unique<System>(*s.m);
  s.y = s.sys->initial_state();
  s.r = solve_static(*s.m, *s.sys, s.y);
  EXPECT_TRUE(s.r.ok) << s.r.message;
  return s;
}

// Observed order of convergence between two errors at N and 2N.
double rate(double e_coarse, double e_fine) { return std::log2(e_coarse / e_fine); }

}  // namespace

TEST(V5_BeamCantilever, TipLoadIsExactAtTheNodesForAnyN) {
  // L = 10 m, EI = 1e6 N m^2, P = 10 N at the tip, no gravity: P L^3/(3 EI)
  // = 3.3333e-3 m, tip slope P L^2/(2 EI) = 5e-4 rad. The Euler-Bernoulli
  // element's cubic Hermite shape is the exact solution of an end-loaded
  // span, so the nodal values are exact for every N (no discretisation
  // error to converge): what remains is the geometric nonlinearity of the
  // corotational element (relative ~ slope^2 ~ 3e-7) and the static tolerance.
  // Asserted: deflection and slope 1e-6, and the section values along the
  // arc: bending moment P (L - s) to 1e-6 of P L, the clamp's reaction P,
  // and the tension: the part of P along the turned axis, P sin(theta(s))
  // <= P 5e-4 (bounded by 6e-4 P).
  const double P = 10, L = 10, EI = 1e6;
  const std::string sec = R"({ "mass_per_length": 100, "diameter": 0.2, "EA": 1e9, "EI": 1e6 })";
  for (int N : {1, 2, 4, 8}) {
    Solved s = solve(cantilever(N, L, sec, R"({ "name": "P", "type": "external", "body": "b.last", "force": [0, 0, -10] })", 0));
    ASSERT_TRUE(s.r.ok);
    const double d = -position(*s.m, s.y, "b.last").z();
    const BodyDef& tip = s.m->bodies[s.m->body_index.at("b.last")];
    const Quat q(s.y[tip.state_offset + 3], s.y[tip.state_offset + 4], s.y[tip.state_offset + 5], s.y[tip.state_offset + 6]);
    const double slope = -(q.toRotationMatrix().col(0)).z();
    std::printf("beam cantilever N %d: tip %.10e (P L^3/3EI %.10e, %.1e), slope %.10e (%.1e)\n", N, d, P * L * L * L / (3 * EI),
                d / (P * L * L * L / (3 * EI)) - 1, slope, slope / (P * L * L / (2 * EI)) - 1);
    EXPECT_NEAR(d / (P * L * L * L / (3 * EI)), 1.0, 1e-6) << N;
    EXPECT_NEAR(slope / (P * L * L / (2 * EI)), 1.0, 1e-6) << N;
    const auto M = test::channel_value(*s.sys, "b.bending_moment", 0, s.y);
    const auto T = test::channel_value(*s.sys, "b.tension", 0, s.y);
    ASSERT_EQ(int(M.size()), N + 1);
    for (int k = 0; k <= N; ++k) {
      EXPECT_NEAR(M[k], P * (L - k * L / N), 1e-6 * P * L) << N << " node " << k;
      EXPECT_LT(std::abs(T[k]), 6e-4 * P) << N << " node " << k;
    }
    const auto R = test::channel_value(*s.sys, "b.end_first.reaction", 0, s.y);
    EXPECT_NEAR(std::abs(R[2]), P, 1e-6 * P);
  }
}

TEST(V5_BeamCantilever, UnderItsWeightConvergesAsOneOverNSquared) {
  // q = 1000 N/m (100 kg/m, g = 10), L = 10 m, EI = 1e8 N m^2: q L^4/(8 EI)
  // = 1.25e-2 m. The weight is lumped at the nodes (q l, q l/2 at the tip);
  // the element is exact for nodal loads, so the tip deflection is the
  // trapezoidal rule of the influence line x^2 (3L - x)/(6 EI): by
  // Euler-Maclaurin its relative error is h^2/12 f'(L) / (L^4/8) = 1/(3 N^2).
  // Asserted: the discrete sum to 1e-6 (nonlinearity ~ slope^2 ~ 3e-6... of
  // the tip slope 1.7e-3: 3e-6 relative; we allow 1e-5), the observed order
  // log2(e_N / e_2N) within 0.05 of 2, and N^2 e_N within 2 % of 1/3.
  const double q = 1000, L = 10, EI = 1e8, exact = q * L * L * L * L / (8 * EI);
  const std::string sec = R"({ "mass_per_length": 100, "diameter": 0.2, "EA": 1e11, "EI": 1e8 })";
  double prev = 0;
  for (int N : {4, 8, 16, 32}) {
    Solved s = solve(cantilever(N, L, sec, "", 10));
    ASSERT_TRUE(s.r.ok);
    const double d = -position(*s.m, s.y, "b.last").z();
    double sum = 0;
    const double h = L / N;
    for (int k = 1; k <= N; ++k) {
      const double x = k * h, Pk = q * h * (k == N ? 0.5 : 1.0);
      sum += Pk * x * x * (3 * L - x) / (6 * EI);
    }
    const double err = d / exact - 1;
    std::printf("beam cantilever weight N %d: tip %.10e, discrete sum %.10e (%.1e), q L^4/8EI %.10e, error %.4e, N^2 e %.4f\n",
                N, d, sum, d / sum - 1, exact, err, N * N * err);
    EXPECT_NEAR(d / sum, 1.0, 1e-5) << N;
    EXPECT_NEAR(N * N * err, 1.0 / 3, 0.02 / 3) << N;
    if (prev > 0) {
      EXPECT_NEAR(rate(prev, err), 2.0, 0.05) << N;
    }
    prev = err;
  }
}

namespace {

// The load Jacobian of the analytic elements in velocity coordinates (dense).
struct DenseSink : JacobianSink {
  const System& sys;
  Eigen::MatrixXd K, C;
  explicit DenseSink(const System& s) : sys(s), K(Eigen::MatrixXd::Zero(s.velocity_size(), s.velocity_size())), C(K) {}
  void add(int i, int j, const Mat6& Kb, const Mat6& Cb) override {
    const int oi = sys.velocity_offset(i), oj = sys.velocity_offset(j);
    K.block<6, 6>(oi, oj) += Kb;
    C.block<6, 6>(oi, oj) += Cb;
  }
};

// The natural frequencies (rad/s) of the bending in the x-z plane of a
// clamped beam along x: the generalised eigenvalues of the stiffness (the
// beam's analytic Jacobian at the unloaded start) on the lumped masses, the
// clamped node's degrees of freedom removed.
std::vector<double> xz_bending_frequencies(const std::string& scene) {
  auto m = test::compile_ok(scene);
  System sys(*m);
  auto y = sys.initial_state();
  DenseSink sink(sys);
  sys.load_jacobian(0, y.data(), sink);
  std::vector<int> dof;
  std::vector<double> mass;
  for (std::size_t b = 0; b < m->bodies.size(); ++b) {
    const BodyDef& d = m->bodies[b];
    if (!d.dynamic() || int(b) == m->body_index.at("b.0")) continue;
    dof.push_back(sys.velocity_offset(int(b)) + 2), mass.push_back(d.mass);           // z
    dof.push_back(sys.velocity_offset(int(b)) + 4), mass.push_back(d.inertia(1, 1));  // rotation about y
  }
  const int n = int(dof.size());
  Eigen::MatrixXd K(n, n), M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    M(i, i) = mass[i];
    for (int j = 0; j < n; ++j) K(i, j) = -sink.K(dof[i], dof[j]);
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (K + K.transpose()), M);
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[i])));
  return w;
}

}  // namespace

TEST(V5_BeamCantilever, FirstThreeFrequenciesConvergeAtSecondOrder) {
  // EI = 1e6 N m^2, mu = 100 kg/m, L = 10 m: omega_n = (beta_n L)^2
  // sqrt(EI / (mu L^4)), beta_n L = 1.8751, 4.6941, 7.8548 (Euler-Bernoulli,
  // clamped-free). The element's stiffness is the exact cubic Hermite one
  // and the mass is lumped (with the rotary inertia of the half elements):
  // the frequencies converge as h^2 (the lumped mass is a second-order
  // quadrature of the kinetic energy). Asserted: the observed order between
  // N = 32 and 64 within 0.1 of 2 for each of the three modes, and the error
  // at N = 64 below 0.2 % (measured 0.016 %, 0.072 %, 0.14 %: about
  // 0.1-0.2 (beta_n h)^2, docs/verification.md).
  const double bl[3] = {1.875104068711961, 4.694091132974175, 7.854757438237613};
  const double base = std::sqrt(1e6 / (100 * 1e4));
  // The diameter is small (1 cm: rotary inertia of the section per length
  // mu D^2/16): the section's own rotary inertia lowers omega_n by about
  // (beta_n r)^2/2 (Rayleigh beam), 2e-5 at D = 0.1 m for mode 3, a floor
  // that the Euler-Bernoulli closed form does not have; at 1 cm it is 2e-7.
  const std::string sec = R"({ "mass_per_length": 100, "diameter": 0.01, "EA": 1e9, "EI": 1e6 })";
  std::vector<double> prev(3, 0.0);
  for (int N : {8, 16, 32, 64}) {
    const auto w = xz_bending_frequencies(cantilever(N, 10, sec, "", 0));
    ASSERT_GE(w.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      const double exact = bl[i] * bl[i] * base, err = std::abs(w[i] / exact - 1);
      std::printf("beam cantilever frequency %d N %d: %.8f rad/s (exact %.8f), error %.3e%s\n", i + 1, N, w[i], exact, err,
                  prev[i] > 0 ? (", order " + std::to_string(rate(prev[i], err))).c_str() : "");
      if (N == 64) {
        EXPECT_NEAR(rate(prev[i], err), 2.0, 0.1) << "mode " << i + 1;
        EXPECT_LT(err, 2e-3) << "mode " << i + 1;
      }
      prev[i] = err;
    }
  }
}

TEST(V5_BeamCantilever, GeneralizedAlphaFreeVibrationHasTheFirstPeriod) {
  // The cantilever of the frequency test (N = 16) held deflected by a tip
  // load in statics and let go (the load is 10 N at t <= 0 only):
  // generalized_alpha (rho_inf 0.8, dt = T1/200, the beam's analytic
  // Jacobian) must swing it at the first period T1 = 2 pi / omega_1 =
  // 1.7870 s, the release exciting mainly the first mode (97 % of the static
  // tip deflection). Asserted: the mean period over the first 4 cycles
  // (5 zero crossings of the tip the same way) within 0.5 % of T1 (discretisation 0.25 % at N
  // = 16, the step's period error ~1e-4, the higher modes shift single
  // crossings by ~0.1 %), and the amplitude after 5 periods within 5 % of
  // the static deflection P L^3/(3 EI) (the numerical damping of rho_inf 0.8
  // at omega_1 h = 0.03 is ~1e-5 per period, but the higher modes' 3 %
  // add to single peaks).
  const double T1 = 2 * M_PI / (1.875104068711961 * 1.875104068711961 * std::sqrt(1e6 / (100 * 1e4)));
  const std::string sec = R"({ "mass_per_length": 100, "diameter": 0.01, "EA": 1e9, "EI": 1e6 })";
  char analysis[512];
  std::snprintf(analysis, sizeof analysis, R"({ "type": "static" }, { "type": "dynamic", "t_end": %.17g,
      "solver": { "type": "generalized_alpha", "dt": %.17g, "rho_inf": 0.8 } })", 5.3 * T1, T1 / 200);
  auto m = test::compile_ok(cantilever(16, 10, sec, R"({ "name": "P", "type": "external", "body": "b.last", "force": [0, 0, "P"] })",
                                       0, analysis, R"JS("motions": { "P": { "type": "expr", "value": "-10 * (t <= 0)" } },)JS"));
  ASSERT_TRUE(m);
  System sys(*m);
  auto y = sys.initial_state();
  ASSERT_TRUE(solve_static(*m, sys, y).ok);
  const double d0 = -position(*m, y, "b.last").z(), ds = 10 * 1000 / (3 * 1e6);
  EXPECT_NEAR(d0 / ds, 1.0, 1e-6);
  test::Recorder rec;
  rec.n = int(y.size());
  SolverStats stats;
  const Stage& st = m->stages.at(1);
  const IntegrationResult res = st.solver->integrate(sys, y, 0.0, st.t_end, T1 / 200, rec, stats);
  ASSERT_TRUE(res.ok) << res.message;
  const int off = m->bodies[m->body_index.at("b.last")].state_offset + 2;
  std::vector<double> down;  // times where the tip rises through z = 0 (its deflection falls through 0)
  double peak = 0;
  for (std::size_t i = 1; i < rec.t.size(); ++i) {
    const double z0 = rec.y[i - 1][off], z1 = rec.y[i][off];
    if (z0 < 0 && z1 >= 0) down.push_back(rec.t[i - 1] + (rec.t[i] - rec.t[i - 1]) * (-z0) / (z1 - z0));
    if (rec.t[i] > 4.5 * T1) peak = std::max(peak, std::abs(z1));
  }
  ASSERT_GE(down.size(), 5u);
  const double period = (down[4] - down[0]) / 4;
  std::printf("beam free vibration: period %.6f s (T1 %.6f s, %.2e), amplitude after 5 periods %.6e m (static %.6e m), %ld steps\n",
              period, T1, period / T1 - 1, peak, ds, long(stats.steps));
  EXPECT_NEAR(period / T1, 1.0, 5e-3);
  EXPECT_NEAR(peak / ds, 1.0, 0.05);
}

namespace {

// The elastica of a cantilever under a dead tip load across it, P L^2/EI =
// a, by shooting: theta'' = -a cos(theta) on s in [0, 1] with theta(0) = 0,
// theta'(1) = 0, RK4 with n steps, secant on theta'(0) from `guess`; the
// tip's deflection across (v/L) and shortening along (u/L) by the
// trapezoidal rule on the same steps (error ~1e-9 at n = 20000).
struct Elastica {
  double u, v, c;
};
Elastica elastica(double a, double guess) {
  const int n = 20000;
  const double h = 1.0 / n;
  auto run = [&](double c, double* u, double* v) {
    double th = 0, w = c, X = 0, Y = 0;
    for (int i = 0; i < n; ++i) {
      auto f = [&](double t) { return -a * std::cos(t); };
      const double k1t = w, k1w = f(th);
      const double k2t = w + 0.5 * h * k1w, k2w = f(th + 0.5 * h * k1t);
      const double k3t = w + 0.5 * h * k2w, k3w = f(th + 0.5 * h * k2t);
      const double k4t = w + h * k3w, k4w = f(th + h * k3t);
      const double th1 = th + h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      X += 0.5 * h * (std::cos(th) + std::cos(th1)), Y += 0.5 * h * (std::sin(th) + std::sin(th1));
      th = th1, w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    }
    if (u) *u = 1 - X, *v = Y;
    return w;
  };
  double c0 = guess, c1 = guess * 1.01, f0 = run(c0, nullptr, nullptr), f1 = run(c1, nullptr, nullptr);
  for (int it = 0; it < 60 && std::abs(f1) > 1e-13; ++it) {
    const double c2 = c1 - f1 * (c1 - c0) / (f1 - f0);
    c0 = c1, f0 = f1, c1 = c2, f1 = run(c1, nullptr, nullptr);
  }
  Elastica e{0, 0, c1};
  run(c1, &e.u, &e.v);
  return e;
}

// The same at a, by continuation from a = 1 in steps of 1/2 (each start
// the last root scaled by a): the physical branch (from a = 10 with the
// guess a the secant finds another root, a deflection beyond vertical).
Elastica elastica_at(double a) {
  Elastica e = elastica(1.0, 0.9);
  for (double ai = 1.5; ai <= a + 1e-12; ai += 0.5) e = elastica(ai, e.c * ai / (ai - 0.5));
  return e;
}

}  // namespace

TEST(BeamElastica, ShootingReproducesMattiassonsTable) {
  // Mattiasson (1981, IJNME 17, 145-153), Table 1: tip u/L, v/L of the
  // cantilever under a dead tip load. The table has five digits: asserted 1e-5.
  const double a[4] = {1, 2, 5, 10}, u[4] = {0.05643, 0.16064, 0.38763, 0.55500}, v[4] = {0.30172, 0.49346, 0.71379, 0.81061};
  for (int j = 0; j < 4; ++j) {
    const Elastica e = elastica_at(a[j]);
    std::printf("elastica a %g: u/L %.6f v/L %.6f (table %.5f %.5f)\n", a[j], e.u, e.v, u[j], v[j]);
    EXPECT_NEAR(e.u, u[j], 1e-5);
    EXPECT_NEAR(e.v, v[j], 1e-5);
  }
}

TEST(BeamElastica, LargeDeflectionCantileverConvergesToTheElastica) {
  // L = 10 m, EI = 1e6 N m^2, EA = 1e13 N (inextensible to 1e-8), dead tip
  // load P = a EI / L^2 across, ramped over 10 static load steps (a motion
  // P t, static time 1). The corotational element's error is that of its linear
  // local theory on chords of length h: O(h^2) in the curvature, so the tip
  // converges at second order. Asserted for a = 10 (tip turned 83 deg): the
  // order between N = 16 and 32 within 0.2 of 2, and the error at N = 32
  // below 1e-3 of L; a = 2 at N = 16 below 1e-3 of L.
  const std::string sec = R"({ "mass_per_length": 1, "diameter": 0.1, "EA": 1e13, "EI": 1e6 })";
  const std::string stat = R"({ "type": "static", "time": 1, "load_steps": 10, "gravity_ramp": false })";
  for (double a : {2.0, 10.0}) {
    const Elastica ref = elastica_at(a);
    double prev = 0;
    for (int N : a == 2 ? std::vector<int>{16} : std::vector<int>{8, 16, 32}) {
      char ramp[256];
      std::snprintf(ramp, sizeof ramp, R"("motions": { "P": { "type": "expr", "value": "-%.17g * t" } },)", a * 1e6 / 100);
      Solved s = solve(cantilever(N, 10, sec, R"({ "name": "P", "type": "external", "body": "b.last", "force": [0, 0, "P"] })", 0,
                                  stat, ramp));
      ASSERT_TRUE(s.r.ok);
      const Vec3 x = position(*s.m, s.y, "b.last");
      const double u = 1 - x.x() / 10, v = -x.z() / 10, err = std::hypot(u - ref.u, v - ref.v);
      std::printf("beam elastica a %g N %d: u/L %.6f v/L %.6f (elastica %.6f %.6f), error %.3e%s\n", a, N, u, v, ref.u, ref.v,
                  err, prev > 0 ? (", order " + std::to_string(rate(prev, err))).c_str() : "");
      if (N == 32) {
        EXPECT_NEAR(rate(prev, err), 2.0, 0.2);
      }
      EXPECT_LT(err, N >= 16 ? 1e-3 : 1e-2) << a << " N " << N;
      prev = err;
    }
  }
}

namespace {

// A quarter ring of radius R in the x-y plane, clamped at (R, 0, 0), free at
// (0, R, 0), N straight elements between nodes on the arc (stress-free
// there), tip force F: the tip's displacement after statics.
Vec3 quarter_ring_tip(int N, const Vec3& F) {
  const double R = 10;
  std::string path = "[";
  for (int k = 0; k <= N; ++k) {
    const double p = 0.5 * M_PI * k / N;
    char b[128];
    std::snprintf(b, sizeof b, "%s[%.17g, %.17g, 0]", k ? ", " : "", R * std::cos(p), R * std::sin(p));
    path += b;
  }
  path += "]";
  char buf[1 << 14];
  std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, 0],
    "assemblies": [ { "name": "b", "type": "beam", "elements": %d, "path": %s,
      "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e9, "EI": 1e6, "GJ": 5e5 },
      "ends": { "first": { "joint": "fixed" } } } ],
    "forces": [ { "name": "P", "type": "external", "body": "b.last", "force": [%.17g, %.17g, %.17g] } ],
    "analysis": [ { "type": "static" } ] })JSON",
                N, path.c_str(), F.x(), F.y(), F.z());
  Solved s = solve(buf);
  if (!s.m) return Vec3::Constant(NAN);
  return position(*s.m, s.y, "b.last") - Vec3(0, R, 0);
}

}  // namespace

TEST(BeamQuarterRing, EndLoadDeflectionsMatchCastigliano) {
  // R = 10 m, EI = 1e6 N m^2, GJ = 5e5 N m^2, EA = 1e9 N, P = 1 N (linear:
  // deflections ~1e-3 m on 10 m). Castigliano on the arc phi in [0, pi/2]
  // from the clamp: a load P along y at the tip (across the tip's tangent)
  // moves it by pi P R^3/(4 EI) + pi P R/(4 EA) along y and P R^3/(2 EI) -
  // P R/(2 EA) along x; a load P along z (out of the plane) bends with
  // M = P R cos(phi) and twists with T = P R (1 - sin(phi)): the tip moves
  // P R^3 (pi/(4 EI) + (3 pi/4 - 2)/GJ) along z. The chords cut the arc:
  // second-order convergence in h (with an h^4 term that is not yet small
  // at N = 16: the measured orders are 1.9 to 2.3). Asserted: order between
  // N = 16 and 32 within 0.35 of 2 for each, relative error at N = 32 below 1e-3.
  const double R = 10, EI = 1e6, GJ = 5e5, EA = 1e9, P = 1;
  const double dy = M_PI * P * R * R * R / (4 * EI) + M_PI * P * R / (4 * EA);
  const double dx = P * R * R * R / (2 * EI) - P * R / (2 * EA);
  const double dz = P * R * R * R * (M_PI / (4 * EI) + (0.75 * M_PI - 2) / GJ);
  double prev[3] = {0, 0, 0};
  for (int N : {8, 16, 32}) {
    const Vec3 a = quarter_ring_tip(N, Vec3(0, P, 0)), b = quarter_ring_tip(N, Vec3(0, 0, P));
    const double err[3] = {std::abs(a.y() / dy - 1), std::abs(a.x() / dx - 1), std::abs(b.z() / dz - 1)};
    std::printf("quarter ring N %d: in-plane %.8e %.8e (Castigliano %.8e %.8e), out of plane %.8e (%.8e); errors %.2e %.2e %.2e\n",
                N, a.y(), a.x(), dy, dx, b.z(), dz, err[0], err[1], err[2]);
    for (int i = 0; i < 3; ++i) {
      if (N == 32) {
        EXPECT_NEAR(rate(prev[i], err[i]), 2.0, 0.35) << i;
        EXPECT_LT(err[i], 1e-3) << i;
      }
      prev[i] = err[i];
    }
  }
}

TEST(Beam, NodesSegmentsRangesAndAliases) {
  // N elements: N + 1 node bodies NAME.0 .. NAME.N with NAME.first/last, the
  // axis as N segments from node k to node k + 1 (origins), the values along
  // the arc at the nodes k l0, the radius of the largest section.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0], "assemblies": [ { "name": "s", "type": "beam", "elements": 4,
      "path": [[0, 0, 0], [4, 0, 0], [8, 0, -1]],
      "sections": [ { "from_arc": 0, "to_arc": 4, "section": { "mass_per_length": 10, "diameter": 0.3, "EA": 1e8, "EI": 1e6 } } ],
      "section": { "mass_per_length": 5, "diameter": 0.2, "EA": 1e8, "EI": 1e5 } } ] })");
  ASSERT_TRUE(m);
  for (int k = 0; k <= 4; ++k) EXPECT_TRUE(m->body_index.count("s." + std::to_string(k))) << k;
  EXPECT_EQ(m->body_index.at("s.first"), m->body_index.at("s.0"));
  EXPECT_EQ(m->body_index.at("s.last"), m->body_index.at("s.4"));
  const ForceElement* beam = nullptr;
  for (const auto& f : m->forces)
    if (f->type == "beam") beam = f.get();
  ASSERT_TRUE(beam);
  const auto seg = beam->axis_segments();
  ASSERT_EQ(seg.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(seg[k].a.body, m->body_index.at("s." + std::to_string(k)));
    EXPECT_EQ(seg[k].b.body, m->body_index.at("s." + std::to_string(k + 1)));
    EXPECT_EQ(seg[k].a.local.norm(), 0.0);
  }
  EXPECT_DOUBLE_EQ(beam->axis_radius(), 0.15);
  const auto s = beam->range_abscissa();
  ASSERT_EQ(s.size(), 5u);
  const double L = 4 + std::sqrt(17.0);
  EXPECT_NEAR(s[4], L, 1e-12);
  // Lumped masses: the first two elements (midpoints at L/8, 3L/8 < 4) take
  // the 10 kg/m section, the others 5 kg/m: node 2 has (10 + 5) l/2.
  const double l = L / 4;
  EXPECT_NEAR(m->bodies[m->body_index.at("s.2")].mass, 7.5 * l, 1e-9);
  EXPECT_NEAR(m->bodies[m->body_index.at("s.0")].mass, 5 * l, 1e-9);
  EXPECT_NEAR(m->bodies[m->body_index.at("s.4")].mass, 2.5 * l, 1e-9);
}

TEST(Beam, BadBeamsAreReported) {
  const std::string e = test::compile_errors(R"({ "assemblies": [
    { "name": "a", "type": "beam", "elements": 4, "from": [0, 0, 0], "to": [10, 0, 0],
      "sections": [ { "from_arc": 0, "to_arc": 6, "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8, "EI": 1e5 } },
                    { "from_arc": 5, "to_arc": 10, "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8, "EI": 1e5 } } ] },
    { "name": "b", "type": "beam", "elements": 4, "from": [0, 0, 0], "to": [10, 0, 0],
      "sections": [ { "from_arc": 0, "to_arc": 4, "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8, "EI": 1e5 } } ] },
    { "name": "c", "type": "beam", "elements": 4, "from": [0, 0, 0], "to": [10, 0, 0],
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8 } },
    { "name": "d", "type": "beam", "elements": 4, "from": [0, 0, 0] , "to": [10, 0, 0]},
    { "name": "e", "type": "beam", "elements": 4, "from": [0, 0, 0], "to": [10, 0, 0],
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8, "EI": 1e5 }, "sections": [ { "from_arc": 3, "to_arc": 2,
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e8, "EI": 1e5 } } ] } ] })");
  EXPECT_NE(e.find("/assemblies/0/sections/1/from_arc: section ranges overlap"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/1/sections: element 2 (midpoint at arc length 6.25 m) is in no 'sections' range"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/2/section: a beam needs bending and torsional stiffness"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/3/section: a beam needs a 'section'"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/4/sections/0/to_arc: a section range must end after it starts"), std::string::npos) << e;
}
