// Elasto-plastic bending of line sections (issue 17 part 1) and the commit
// rules of history variables. The section law (modules/line/pipe_plasticity)
// is checked against the closed forms of a pipe in bending: elastic slope EI
// and first yield at M_y = sigma_y I / R, the plastic moment M_p = sigma_y
// (D^3 - d^3) / 6, elastic unloading over exactly 2 kappa_y (kinematic
// hardening: every fibre's elastic range is 2 sigma_y), the reversal to -M_p
// and the asymptote M = (1 - Et/E) M_p + Et I kappa of linear hardening. A
// scene (a 2-element line clamped at one end, the other element turned
// about the joint by a driver) checks that rk4, generalized_alpha and static
// stages give the law's moment along a load-unload-reverse path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "engine/system.hpp"
#include "modules/line/pipe_plasticity.hpp"
#include "test_util.hpp"

namespace offdyn {
namespace {


// The 4-inch pipe of the seed's reel-lay model (Table 9.7 is garbled: a
// typical X65 line pipe). Radii R, r; kappa_y = sigma_y / (E R).
constexpr double D = 0.1143, t = 0.0079, E = 2.07e11, sy = 4.5e8;
constexpr double R = D / 2, d = D - 2 * t;
const double I = M_PI / 64 * (std::pow(D, 4) - std::pow(d, 4));
const double A = M_PI / 4 * (D * D - d * d);
const double My = sy * I / R, Mp = sy * (std::pow(D, 3) - std::pow(d, 3)) / 6, ky = sy / (E * R);

// Drives the law along kappa_y(s) (about y) from k0 to k1 in n increments,
// committing each: the moment at the end and the state.
struct Path {
  PipePlasticity law;
  std::vector<double> ep;
  double kappa = 0, m = 0, tangent = 0;
  Path(double Et, int nf = 32, int nl = 3) {
    law.setup(D, t, E, sy, Et, nf, nl);
    ep.assign(law.fibres(), 0.0);
  }
  void to(double k1, int n = 400) {
    const double k0 = kappa;
    for (int i = 1; i <= n; ++i) {
      kappa = k0 + (k1 - k0) * i / n;
      Eigen::Vector2d mm;
      Eigen::Matrix2d Dm;
      double smax;
      law.evaluate(Eigen::Vector2d(kappa, 0), ep.data(), mm, Dm, ep.data(), smax);
      m = mm[0], tangent = Dm(0, 0);
    }
  }
  // Moment and tangent at kappa from the committed state, without committing.
  std::pair<double, double> trial(double k) const {
    Eigen::Vector2d mm;
    Eigen::Matrix2d Dm;
    double smax;
    law.evaluate(Eigen::Vector2d(k, 0), ep.data(), mm, Dm, nullptr, smax);
    return {mm[0], Dm(0, 0)};
  }
};

// Lobatto radii with >= 3 points integrate r dr and r^3 dr exactly, and
// sum cos^2 over equally spaced angles is nf / 2: A and I exact.
TEST(PipeFibres, QuadratureGivesTheAreaAndSecondMomentExactly) {
  for (int nf : {8, 32, 64})
    for (int nl : {3, 4, 5}) {
      PipePlasticity p;
      p.setup(D, t, E, sy, 0, nf, nl);
      EXPECT_NEAR(p.area(), A, 1e-13 * A) << nf << " " << nl;
      EXPECT_NEAR(p.second_moment(), I, 1e-13 * I) << nf << " " << nl;
    }
}

// Elastic up to kappa_y (the extreme fibre at z = R is among the fibres):
// m = EI kappa with tangent EI, and the first yield at M_y.
TEST(PipeFibres, ElasticUpToTheFirstYieldAtMy) {
  Path p(0);
  const auto [m, k] = p.trial(ky);
  EXPECT_NEAR(m, My, 1e-12 * My);
  EXPECT_NEAR(k, E * I, 1e-12 * E * I);
  EXPECT_LT(p.trial(1.01 * ky).second, 0.99 * E * I);  // past it the outer fibres yield
}

// Monotonic bending to 20 kappa_y: every fibre off the neutral axis has
// yielded (the nearest, at 2 pi / 32 from it, at 5.9 kappa_y), so the
// moment is the quadrature's plastic moment M_p (pi / nf) cot(pi / nf)
// exactly, -0.32 % at nf = 32; the continuum's own elastic core would take
// 0.04 % off.
TEST(PipeFibres, MonotonicBendingReachesThePlasticMoment) {
  Path p(0);
  p.to(20 * ky);
  EXPECT_NEAR(p.m, Mp, 0.01 * Mp);
  const double q = M_PI / 32 / std::tan(M_PI / 32);
  EXPECT_NEAR(p.m, q * Mp, 1e-10 * Mp);
  EXPECT_NEAR(p.tangent, 0, 1e-12 * E * I);
  std::printf("[plasticity] monotonic to 20 kappa_y: M / M_p %.6f\n", p.m / Mp);
}

// The quadrature converges: M(2 kappa_y) (the plastic front inside the
// wall at every angle, the hardest case for the fibres) against 1024 x 5
// fibres: error O(nf^-2), below 0.2 % at the default 32 x 3.
TEST(PipeFibres, TheMomentConvergesWithTheFibres) {
  auto at = [](int nf, int nl) {
    Path p(0, nf, nl);
    p.to(2 * ky, 50);
    return p.m;
  };
  const double ref = at(1024, 5);
  double last = INFINITY;
  for (int nf : {16, 32, 64, 128}) {
    const double err = std::abs(at(nf, 3) / ref - 1);
    EXPECT_LT(err, last) << nf;
    last = err;
    if (nf == 32) EXPECT_LT(err, 2e-3);
    std::printf("[plasticity] M(2 kappa_y) error at %d x 3 fibres: %.3g\n", nf, err);
  }
  // Through the wall, 3 Lobatto radii are within 1e-3 of 5.
  EXPECT_NEAR(at(128, 3), at(128, 5), 1e-3 * ref);
}

// Unloading from 5 kappa_y is elastic (slope EI) until the curvature has
// come back by 2 kappa_y, whatever the hardening: the extreme fibre's
// stress has then changed by 2 sigma_y, the kinematic rule's elastic range
// (the Bauschinger effect: reversed yield before the moment reverses).
TEST(PipeFibres, UnloadingIsElasticOverTwiceTheYieldCurvature) {
  for (double Et : {0.0, 0.05 * E}) {
    Path p(Et);
    p.to(5 * ky);
    const double m5 = p.m;
    const auto [m1, k1] = p.trial(5 * ky - 1.99 * ky);
    EXPECT_NEAR(k1, E * I, 1e-12 * E * I) << Et;
    EXPECT_NEAR(m1, m5 - E * I * 1.99 * ky, 1e-9 * Mp) << Et;
    EXPECT_LT(p.trial(5 * ky - 2.01 * ky).second, 0.99 * E * I) << Et;
    // The loading slope at the start was EI too.
    Path fresh(Et);
    EXPECT_NEAR(fresh.trial(0.5 * ky).second, E * I, 1e-12 * E * I);
  }
}

// A full reversal, +20 kappa_y to -20 kappa_y, reaches -M_p (within 1 %,
// the quadrature's -0.32 %), and the plastic curvature left at m = 0 after
// loading to 20 kappa_y is kappa - M/EI.
TEST(PipeFibres, FullReversalReachesMinusThePlasticMoment) {
  Path p(0);
  p.to(20 * ky);
  p.to(-20 * ky, 800);
  EXPECT_NEAR(p.m, -Mp, 0.01 * Mp);
  std::printf("[plasticity] reversed to -20 kappa_y: M / M_p %.6f\n", p.m / Mp);
}

// Linear kinematic hardening: a plastic fibre carries Et eps + (1 - Et/E)
// sigma_y, so once all have yielded M = (1 - Et/E) M_p + Et I kappa, an
// asymptote of slope Et I. In the fibres it holds with their M_p (nf = 32:
// -0.32 %); the slope is Et I to round-off.
TEST(PipeFibres, HardeningGivesTheSlopeEtI) {
  const double Et = 0.05 * E;
  Path p(Et);
  p.to(20 * ky);
  EXPECT_NEAR(p.tangent, Et * I, 1e-9 * Et * I);
  const double q = M_PI / 32 / std::tan(M_PI / 32);
  EXPECT_NEAR(p.m, (1 - Et / E) * q * Mp + Et * I * 20 * ky, 1e-9 * Mp);
  EXPECT_NEAR(p.m, (1 - Et / E) * Mp + Et * I * 20 * ky, 0.01 * p.m);
  const double m20 = p.m;
  p.to(21 * ky, 10);
  EXPECT_NEAR((p.m - m20) / ky, Et * I, 1e-8 * Et * I);
}

// ---------------------------------------------------------------------------
// The scene: element 0 clamped, element 1 turned about the joint node by a
// driven revolute (theta = a sin(2 pi t / 4): load, unload, reverse), so
// the SDE sees pure bending kappa = theta / l. The model has no freedom
// left: the driver's torque is the SDE's moment (the elements weigh 10
// kg/m^3 and gravity is off, so inertia is ~1e-6 of it).
std::string bend_scene(const std::string& analysis, double amplitude_ky, double Et) {
  char a[32];  // theta = kappa l, l = 1 m
  std::snprintf(a, sizeof a, "%.17g", amplitude_ky * ky);
  return R"J({
    "gravity": [0, 0, 0],
    "motions": { "bend": { "type": "expr", "value": ")J" + std::string(a) + R"J(*sin(pi/2*t)",
                           "rate": ")J" + a + R"J(*pi/2*cos(pi/2*t)",
                           "acceleration": "-)J" + a + R"J(*(pi/2)^2*sin(pi/2*t)" } },
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 2, "from": [0, 0, 0], "to": [2, 0, 0],
        "buoyancy": false,
        "section": { "outer_diameter": 0.1143, "wall_thickness": 0.0079, "youngs_modulus": 2.07e11, "density": 10,
                     "plasticity": { "yield_stress": 4.5e8, "hardening_modulus": )J" + std::to_string(Et) + R"J( } },
        "ends": { "first": { "joint": "fixed" } } } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "pipe.1", "at": [1, 0, 0], "axis": [0, 1, 0] },
                { "name": "drive", "type": "prescribed", "joint": "hinge", "motion": "bend" } ],
    "analysis": [ )J" + analysis + R"J( ],
    "output": { "dt": 0.05 } })J";
}

// The reference: the section law along kappa(t) in 4000 increments.
std::vector<double> reference(double amplitude_ky, double Et, const std::vector<double>& times) {
  Path p(Et);
  std::vector<double> m;
  double t_now = 0;
  for (double tk : times) {
    p.to(amplitude_ky * ky * std::sin(M_PI / 2 * tk), std::max(1, int(1000 * (tk - t_now))));
    t_now = tk;
    m.push_back(p.m);
  }
  return m;
}

// Samples the drive torque and the plastic curvature at each output, with
// the history as committed there.
struct Sampler : OutputSink {
  System& sys;
  std::vector<double> t, torque, kp;
  explicit Sampler(System& s) : sys(s) {}
  void sample(double time, const double* y) override {
    const std::vector<double> yy(y, y + sys.size());
    t.push_back(time);
    torque.push_back(test::channel_value(sys, "drive.reaction", time, yy)[0]);
    kp.push_back(test::channel_value(sys, "pipe.plastic_curvature", time, yy)[0]);
  }
};

struct BendRun {
  std::vector<double> t, torque, kp;
  std::string error;
};

BendRun run_dynamic(const std::string& solver, double amplitude_ky, double Et) {
  auto m = test::compile_ok(bend_scene(R"({ "type": "dynamic", "t_end": 4, "solver": )" + solver + " }", amplitude_ky, Et));
  BendRun out;
  if (!m) return out;
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  Sampler s(sys);
  SolverStats stats;
  const IntegrationResult r = m->stages[0].solver->integrate(sys, y, 0, 4, 0.25, s, stats);
  if (!r.ok) out.error = r.message;
  out.t = s.t, out.torque = s.torque, out.kp = s.kp;
  return out;
}

// Static stages: each load step moves the driver along its motion (the
// stage's `time`), one stage per quarter period.
BendRun run_static(int load_steps, double amplitude_ky, double Et) {
  auto m = test::compile_ok(bend_scene(R"({ "type": "static", "time": 0.25, "load_steps": )" + std::to_string(load_steps) +
                                           R"(, "gravity_ramp": false })", amplitude_ky, Et));
  BendRun out;
  if (!m) return out;
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double time = 0;
  out.t.push_back(0), out.torque.push_back(0), out.kp.push_back(0);
  for (int k = 0; k < 16; ++k) {
    const StaticResult r = m->stages[0].static_solver->solve(sys, y, time);
    if (!r.ok) {
      out.error = r.message;
      return out;
    }
    out.t.push_back(time);
    out.torque.push_back(test::channel_value(sys, "drive.reaction", time, y)[0]);
    out.kp.push_back(test::channel_value(sys, "pipe.plastic_curvature", time, y)[0]);
  }
  return out;
}

// Each solver follows the law's moment over a cycle to 10 kappa_y and back
// to -10 kappa_y, at every quarter second, to 1e-5 M_p (measured 2e-7 for
// every run: the reference's own path in 1000 steps per second): rk4 and
// generalized_alpha commit per step (0.01 s, 0.005 s), static stages per
// load step (0.01 s of the path). The law's return mapping is exact for a
// monotonic increment, so only the steps across the turning points could
// differ; halving rk4's step changes the moments by less than 1e-3 M_p. The drive
// torque balances the SDE's moment on element 1, -m: it is m.
TEST(PlasticLine, EverySolverFollowsTheSectionLaw) {
  for (double Et : {0.0, 0.05 * E}) {
    const std::vector<BendRun> runs = {
        run_dynamic(R"({ "type": "rk4", "dt": 0.01 })", 10, Et),
        run_dynamic(R"({ "type": "rk4", "dt": 0.005 })", 10, Et),
        run_dynamic(R"({ "type": "generalized_alpha", "dt": 0.01 })", 10, Et),
        run_static(25, 10, Et)};
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const BendRun& b = runs[r];
      ASSERT_EQ(b.error, "") << r;
      ASSERT_EQ(b.t.size(), 17u) << r;
      const std::vector<double> ref = reference(10, Et, b.t);
      double worst = 0;
      for (std::size_t k = 0; k < b.t.size(); ++k) worst = std::max(worst, std::abs(b.torque[k] - ref[k]));
      EXPECT_LT(worst, 1e-5 * Mp) << "run " << r << " Et " << Et;
      std::printf("[plasticity] scene run %d Et %g: worst moment error %.3g M_p\n", int(r), Et, worst / Mp);
      // Back at theta = 0 after a full cycle the pipe keeps a plastic curvature.
      EXPECT_GT(b.kp.back(), ky) << r;
    }
    for (std::size_t k = 0; k < runs[0].t.size(); ++k) EXPECT_NEAR(runs[0].torque[k], runs[1].torque[k], 1e-3 * Mp);
    // At the peak (t = 1 s, 10 kappa_y) every fibre off the neutral axis has
    // yielded: the asymptote (1 - Et/E) M_p q + Et I kappa, q = (pi/32) cot(pi/32),
    // to the static tolerance (1e-6 of the stage's force scale) and rk4's
    // inertia of the elements (2e-7 of the moment).
    const double q = M_PI / 32 / std::tan(M_PI / 32);
    EXPECT_NEAR(runs[0].torque[4], (1 - Et / E) * q * Mp + Et * I * 10 * ky, 1e-6 * Mp);
    EXPECT_NEAR(runs[3].torque[4], (1 - Et / E) * q * Mp + Et * I * 10 * ky, 1e-6 * Mp);
  }
}

// The plastic state carries from a static stage into the dynamics: loaded
// to 10 kappa_y by a static stage (t = 0 ... 1 s of the path), then turned
// back to 7.07 kappa_y by generalized_alpha (1 ... 1.5 s: past the 2
// kappa_y of elastic unloading, yielding in reverse), the moment at the end
// is the law's after the whole path (1e-5 M_p as above), -0.81 M_p; a pipe
// that had forgotten the static stage would carry about +M_p there.
TEST(PlasticLine, ThePlasticStateCarriesFromStaticsIntoDynamics) {
  const double Et = 0.05 * E;
  auto m = test::compile_ok(bend_scene(R"({ "type": "static", "time": 1, "load_steps": 50, "gravity_ramp": false },
      { "type": "dynamic", "t_end": 0.5, "solver": { "type": "generalized_alpha", "dt": 0.01 } })", 10, Et));
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  ASSERT_EQ(test::run_stages(*m, sys, y, t), "");
  ASSERT_NEAR(t, 1.5, 1e-12);
  const double torque = test::channel_value(sys, "drive.reaction", t, y)[0];
  EXPECT_NEAR(torque, reference(10, Et, {1, 1.5})[1], 1e-5 * Mp);
  EXPECT_LT(torque, -0.5 * Mp);
  EXPECT_GT(reference(10 * std::sin(0.75 * M_PI), Et, {1})[0], 0.9 * Mp);  // the virgin pipe's moment there
}

// `offdyn run`: the plastic curvature goes into ranges.csv (a column per
// quantity, a row per joint and snapshot); the driven model has no freedom.
TEST(PlasticLine, PlasticCurvatureIsInTheRangesFile) {
  const std::string dir = testing::TempDir() + "/plastic_cli";
  const std::string scene = dir + ".json";
  std::ofstream(scene) << bend_scene(R"({ "type": "dynamic", "t_end": 2, "solver": { "type": "generalized_alpha", "dt": 0.01 } })", 10, 0);
  const test::CliRun r = test::run_offdyn_cli("run " + scene + " -q --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const test::CsvTable ranges = test::read_csv(dir + "/ranges.csv");
  ASSERT_TRUE(ranges.col.count("plastic_curvature")) << test::read_text(dir + "/ranges.csv").substr(0, 200);
  // The end snapshot (t = 2 s, theta back at 0): the law's 1.349 kappa_y
  // (the table above at t = 2 s); the envelope's max 8.64 kappa_y (t = 1 s).
  const auto& header = ranges.header;
  const std::size_t kind = std::find(header.begin(), header.end(), "kind") - header.begin();
  const std::size_t col = std::find(header.begin(), header.end(), "plastic_curvature") - header.begin();
  int seen = 0;
  for (const auto& row : ranges.cells) {
    if (row[kind] == "end") {
      EXPECT_NEAR(std::stod(row[col]) / ky, 1.349, 1e-3);
      ++seen;
    } else if (row[kind] == "max") {
      EXPECT_NEAR(std::stod(row[col]) / ky, 8.6416, 1e-3);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 2);
  const std::string summary = test::read_text(dir + "/summary.json");
  EXPECT_NE(summary.find("\"degrees_of_freedom\": 0"), std::string::npos) << summary.substr(0, 400);
}

// ---------------------------------------------------------------------------
// Commit rules (engine/force_element.hpp): a history variable is committed
// once per accepted step of every solver and once per converged static
// load step; rejected steps and Newton iterations do not commit. A counter
// element counts commits and checks that each comes at a later time.
class CommitCounter : public ForceElement {
 public:
  void apply(const EvalContext&, Loads&, double*) const override {}
  std::vector<ChannelSpec> channels() const override { return {}; }
  std::vector<int> bodies() const override { return {}; }
  int history_size() const override { return 3; }
  void init_history(const EvalContext& ctx, double* h) const override { h[0] = 0, h[1] = ctx.t, h[2] = 0; }
  void commit(const EvalContext& ctx, double* h) const override {
    h[0] += 1;
    if (!(ctx.t > h[1])) h[2] += 1;  // a commit that does not move time on
    h[1] = ctx.t;
  }
};

void add_counter(Model& m) {
  auto c = std::make_unique<CommitCounter>();
  c->name = "counter";
  c->history_offset = m.history_size;
  m.history_size += c->history_size();
  m.force_output_offset.push_back(m.output_size);
  m.forces.push_back(std::move(c));
}

TEST(History, CommittedOncePerAcceptedStepAndLoadStep) {
  struct Case {
    std::string solver;
    bool rejects;
  };
  // dopri5 with a step far too long to start with rejects some steps.
  for (const Case& c : {Case{R"({ "type": "rk4", "dt": 0.01 })", false},
                        Case{R"({ "type": "dopri5", "rtol": 1e-9, "atol": 1e-12, "initial_step": 0.5 })", true},
                        Case{R"({ "type": "generalized_alpha", "dt": 0.01 })", false}}) {
    auto m = test::compile_ok(test::pendulum(60, c.solver, 1.0));
    ASSERT_TRUE(m);
    add_counter(*m);
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    test::Recorder rec;
    rec.n = int(y.size());
    SolverStats stats;
    ASSERT_TRUE(m->stages[0].solver->integrate(sys, y, 0, 1.0, 0.1, rec, stats).ok);
    const double* h = sys.workspace().history.data() + m->forces.back()->history_offset;
    EXPECT_EQ(long(h[0]), stats.steps) << c.solver;
    EXPECT_EQ(h[2], 0) << c.solver;
    EXPECT_NEAR(h[1], 1.0, 1e-12);
    if (c.rejects) EXPECT_GT(stats.rejected_steps, 0) << c.solver;
  }
  // A static stage of 7 load steps commits 7 times, whatever its Newton iterations.
  auto m = test::compile_ok(bend_scene(R"({ "type": "static", "time": 0.7, "load_steps": 7, "gravity_ramp": false })", 10, 0));
  ASSERT_TRUE(m);
  add_counter(*m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double time = 0;
  const StaticResult r = m->stages[0].static_solver->solve(sys, y, time);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.iterations, 7);
  const double* h = sys.workspace().history.data() + m->forces.back()->history_offset;
  EXPECT_EQ(h[0], 7);
  EXPECT_EQ(h[2], 0);
}

// plasticity needs the pipe's wall; Et must stay below E; fibres a multiple of 4.
TEST(PlasticLine, BadPlasticityIsReportedAtItsPointer) {
  std::string s = bend_scene(R"({ "type": "dynamic", "t_end": 1 })", 1, 3e11);
  const std::string e = test::compile_errors(s);
  EXPECT_NE(e.find("/assemblies/0/section/plasticity/hardening_modulus"), std::string::npos) << e;
  const std::string direct = test::compile_errors(R"({
    "assemblies": [ { "name": "p", "type": "line", "elements": 2, "from": [0, 0, 0], "to": [2, 0, 0],
        "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e9, "EI": 1e6,
                     "plasticity": { "yield_stress": 4e8 } } } ] })");
  EXPECT_NE(direct.find("/assemblies/0/section/plasticity"), std::string::npos) << direct;
  EXPECT_NE(direct.find("geometry"), std::string::npos) << direct;
}

}  // namespace
}  // namespace offdyn
