// Joint locks (`"lock"` on revolute, prismatic and spherical joints, the
// constraint JOINT.lock that stages release and engage) against hand
// statics (the lock carries the load along the coordinates it fixes), the
// released motion against its analytic reference (the pendulum's elliptic
// period, a slider's uniform acceleration), and engaging in a later stage
// against the state where the stage found the joint.
#include <cmath>
#include <cstdio>
#include <map>

#include "engine/stages.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

constexpr double kL = 2, kMass = 1, kG = 9.81;  // the bob of test::pendulum: I = 0.01 kg m^2 about its centre
// Reactions read at a held pose come from one solve of the Schur complement
// G M^-1 G^T, regularised by 1e-12 of its largest diagonal term: a relative
// error of 1e-12 times its condition (4e2 / 1e-1 for the pendulum: 1/m + L^2/I
// against the smallest eigenvalue), measured 2e-9 at most.
constexpr double kReaction = 1e-8;

// test::pendulum's bob on a `joint` (revolute about y or spherical) at the
// origin, at theta0 from the vertical in the x-z plane, spinning at `spin`
// (rad/s) about the string (consistent with a joint at the origin).
std::string pendulum(const char* joint, double theta0_deg, double spin, const char* lock, const std::string& analysis) {
  const double th = theta0_deg * M_PI / 180, sx = std::sin(th), cz = -std::cos(th);
  char s[2048];
  std::snprintf(s, sizeof s, R"JSON({ "gravity": [0, 0, %.17g],
    "bodies": [ { "name": "bob", "type": "rigid", "mass": %.17g, "inertia": [0.01, 0.01, 0.01],
                  "position": [%.17g, 0, %.17g], "angular_velocity": [%.17g, 0, %.17g] } ],
    "joints": [ { "name": "pin", "type": "%s", "body1": "ground", "body2": "bob", "at": [0, 0, 0]%s, "lock": %s } ],
    "output": { "dt": 1e-3 },
    "analysis": %s })JSON",
                -kG, kMass, kL * sx, kL * cz, spin * sx, spin * cz, joint,
                std::string(joint) == "revolute" ? R"(, "axis": [0, 1, 0])" : "", lock, analysis.c_str());
  return s;
}

Vec3 position(const std::vector<double>& y) { return Vec3(y[0], y[1], y[2]); }
// The moment of the bob's weight about the pin, world.
Vec3 weight_moment(const std::vector<double>& y) { return position(y).cross(Vec3(0, 0, -kMass * kG)); }

// Upward zero crossings of the bob's x after t0, linearly interpolated between outputs.
std::vector<double> upward_crossings(const test::Recorder& rec, double t0) {
  std::vector<double> tc;
  for (std::size_t i = 1; i < rec.t.size(); ++i) {
    const double a = rec.y[i - 1][0], b = rec.y[i][0];
    if (rec.t[i - 1] >= t0 && a < 0 && b >= 0) tc.push_back(rec.t[i - 1] + (rec.t[i] - rec.t[i - 1]) * (-a) / (b - a));
  }
  return tc;
}

struct Staged {
  std::unique_ptr<Model> model;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  double t = 0;
  test::Recorder rec;
  std::vector<std::vector<double>> y_after;  // the state after each stage that ran
  std::vector<std::string> channels;          // read after each stage (the lock's, before a later stage releases it)
  std::vector<std::map<std::string, std::vector<double>>> after;
  std::string error;
  Vec3 vec(std::size_t stage, const std::string& name) const { return Vec3(after[stage].at(name).data()); }
};

void run(Staged& r, const std::string& scene, std::vector<std::string> channels = {}) {
  r.channels = std::move(channels);
  r.model = test::compile_ok(scene);
  ASSERT_TRUE(r.model);
  r.sys = std::make_unique<System>(*r.model);
  r.y = r.sys->initial_state();
  r.rec.n = int(r.y.size());
  r.error = offdyn::run_stages(*r.model, *r.sys, r.y, r.t, r.rec,
                               [&r](const Stage&, const StageOutcome& o) {
                                 if (!o.ran || !o.ok) return;
                                 r.y_after.push_back(r.y);
                                 r.after.emplace_back();
                                 for (const auto& c : r.channels) r.after.back()[c] = test::channel_value(*r.sys, c, r.t, r.y);
                               });
}

// Largest |Phi| (the held lock included) and displacement of the bob from
// y_ref over the recorded outputs in [t0, t1].
std::pair<double, double> drift(Staged& r, double t0, double t1, const std::vector<double>& y_ref) {
  double phi = 0, moved = 0;
  for (std::size_t i = 0; i < r.rec.t.size(); ++i) {
    if (r.rec.t[i] < t0 || r.rec.t[i] > t1) continue;
    phi = std::max(phi, r.sys->constraint_residual(r.rec.t[i], r.rec.y[i].data()).first);
    moved = std::max(moved, (position(r.rec.y[i]) - position(y_ref)).norm());
  }
  return {phi, moved};
}

const char* kRk4 = R"({ "type": "rk4", "dt": 1e-3 })";

}  // namespace

class LockedPendulum : public testing::TestWithParam<const char*> {};

// A statics stage with the lock, a dynamic second locked, then released:
// the lock carries the weight's moment m g L sin(theta0) about the pin
// (revolute: about the axis; spherical: the whole moment), the bob stays
// put while locked, and released from rest it swings with the period
// 4 sqrt(Leq/g) K(sin(theta0/2)) (test::pendulum_period).
TEST_P(LockedPendulum, HoldsTheWeightAndReleasedSwingsWithTheEllipticPeriod) {
  const char* joint = GetParam();
  const double th0 = 20, T = test::pendulum_period(th0);
  char analysis[512];
  std::snprintf(analysis, sizeof analysis,
                R"([ { "type": "static" }, { "type": "dynamic", "t_end": 1, "solver": %s },
                     { "type": "dynamic", "t_end": %.17g, "release": ["pin.lock"], "solver": %s } ])",
                kRk4, 3.2 * T, kRk4);
  Staged r;
  run(r, pendulum(joint, th0, 0, "true", analysis), {"pin.lock.moment", "pin.lock.force", "pin.lock.reaction", "pin.reaction"});
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.y_after.size(), 3u);
  const std::vector<double>& ys = r.y_after[0];
  const double mgl = kMass * kG * kL * std::sin(th0 * M_PI / 180);
  const Vec3 M = r.vec(0, "pin.lock.moment");
  // The lock holds the start: the reactions are exact but for kReaction.
  EXPECT_NEAR((position(ys) - position(r.sys->initial_state())).norm(), 0, 1e-12);
  EXPECT_NEAR((M - Vec3(0, -mgl, 0)).norm(), 0, kReaction * mgl) << M.transpose();
  EXPECT_NEAR(r.vec(0, "pin.lock.force").norm(), 0, kReaction * mgl);
  EXPECT_NEAR((r.vec(0, "pin.reaction") - Vec3(0, 0, kMass * kG)).norm(), 0, kReaction * kMass * kG);
  const std::vector<double> reaction = r.after[0].at("pin.lock.reaction");
  if (std::string(joint) == "revolute") {
    ASSERT_EQ(reaction.size(), 1u);
    EXPECT_NEAR(reaction[0], -mgl, kReaction * mgl);  // about +y, the joint axis
  } else {
    ASSERT_EQ(reaction.size(), 3u);  // ground's joint axes are the world's
    EXPECT_NEAR((Vec3(reaction.data()) - M).norm(), 0, kReaction * mgl);
  }
  // Locked, the bob moves only by the projection's drift (tolerance 1e-11 m, rad).
  const auto [phi, moved_locked] = drift(r, 0, 1.0, ys);
  const double phi_released = drift(r, 1.0 + 1e-9, r.t, ys).first;
  EXPECT_LT(moved_locked, 1e-10);
  EXPECT_LT(phi, 1e-10);
  EXPECT_LT(phi_released, 1e-10);
  // Released: 1 ms outputs interpolate a crossing to ~1e-8 s and rk4 at
  // dt = 1e-3 errs far less (test_joints V2): the same 2e-6 of the period.
  const std::vector<double> tc = upward_crossings(r.rec, 1.0);
  ASSERT_GE(tc.size(), 3u);
  for (std::size_t i = 1; i < tc.size(); ++i) EXPECT_NEAR(tc[i] - tc[i - 1], T, 2e-6 * T) << joint;
  const double T0 = 2 * M_PI * std::sqrt((0.01 + kMass * kL * kL) / (kMass * kL) / kG);
  std::printf("[locks] %s: lock moment %.12f N m (m g L sin th0 %.12f), locked drift %.1e m, max |Phi| %.1e "
              "(released %.1e); released period %.9f s (elliptic %.9f, small-angle %.9f)\n",
              joint, -M.y(), mgl, moved_locked, phi, phi_released, (tc.back() - tc.front()) / (tc.size() - 1), T, T0);
}

INSTANTIATE_TEST_SUITE_P(Joints, LockedPendulum, testing::Values("revolute", "spherical"));

// A 10 kg block on a prismatic joint up a 30 degree slope, locked: the lock
// carries the weight's component along the axis, m g sin(a), the joint the
// normal part. Released, it slides down with g sin(a): s = -g sin(a) t^2 / 2,
// which rk4 integrates exactly (a quadratic).
TEST(Locks, LockedPrismaticCarriesTheWeightAlongItsAxis) {
  const double a = 30 * M_PI / 180, m = 10;
  const Vec3 axis(std::cos(a), 0, std::sin(a));
  char s[1024];
  std::snprintf(s, sizeof s, R"JSON({ "gravity": [0, 0, %.17g],
    "bodies": [ { "name": "block", "type": "rigid", "mass": %.17g, "inertia": [1, 1, 1] } ],
    "joints": [ { "name": "slide", "type": "prismatic", "body1": "ground", "body2": "block",
                  "axis": [%.17g, 0, %.17g], "lock": true } ],
    "analysis": [ { "type": "static" },
                  { "type": "dynamic", "t_end": 1, "release": ["slide.lock"], "solver": %s } ] })JSON",
                -kG, m, axis.x(), axis.z(), kRk4);
  Staged r;
  run(r, s, {"slide.lock.reaction", "slide.lock.force", "slide.lock.moment", "slide.reaction"});
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.y_after.size(), 2u);
  const std::vector<double>& ys = r.y_after[0];
  const double W = m * kG, along = W * std::sin(a);
  // Held at the start: exact but for kReaction.
  const double held = r.after[0].at("slide.lock.reaction")[0];
  EXPECT_NEAR(held, along, kReaction * W);
  EXPECT_NEAR((r.vec(0, "slide.lock.force") - along * axis).norm(), 0, kReaction * W);
  EXPECT_NEAR(r.vec(0, "slide.lock.moment").norm(), 0, kReaction * W);
  const Vec3 normal = r.vec(0, "slide.reaction");
  EXPECT_NEAR((normal - (Vec3(0, 0, W) - along * axis)).norm(), 0, kReaction * W);
  // Released: rk4 is exact for constant acceleration; what is left is the
  // projection (1e-11) and round-off over 1000 steps.
  const Vec3 d = position(r.y) - position(ys);
  const double s_exact = -0.5 * kG * std::sin(a);
  std::printf("[locks] prismatic: lock force %.12f N (m g sin a %.12f), slide after 1 s %.12f m (exact %.12f)\n",
              held, along, d.dot(axis), s_exact);
  EXPECT_NEAR(d.dot(axis), s_exact, 1e-9);
  EXPECT_NEAR((d - d.dot(axis) * axis).norm(), 0, 1e-9);
  // Released, the lock carries nothing.
  EXPECT_EQ(r.after[1].at("slide.lock.reaction")[0], 0.0);
}

class EngageHolds : public testing::TestWithParam<std::tuple<const char*, const char*>> {};

// A lock that starts released: the pendulum swings from 60 degrees for
// 0.5 s (the spherical one also spins about the string, so that it stops
// at a general attitude); a static stage engages the lock, which holds the
// bob where the swing left it (not at the start), carrying the weight's
// moment there; a dynamic stage on each solver then keeps it there.
TEST_P(EngageHolds, WhereTheStageFindsTheJoint) {
  const auto [joint, solver] = GetParam();
  const bool spherical = std::string(joint) == "spherical";
  const std::string analysis = std::string(R"([ { "type": "dynamic", "t_end": 0.5, "solver": )") + kRk4 +
                               R"( }, { "type": "static", "engage": ["pin.lock"] },
                                      { "type": "dynamic", "t_end": 2, "solver": )" + solver + " } ]";
  Staged r;
  run(r, pendulum(joint, 60, spherical ? 1.0 : 0.0, "\"released\"", analysis), {"pin.lock.moment", "pin.lock.reaction"});
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.y_after.size(), 3u);
  const std::vector<double> &y1 = r.y_after[0], &y2 = r.y_after[1];
  const Vec3 p1 = position(y1);
  const double th1 = std::atan2(p1.x(), -p1.z()) * 180 / M_PI;
  ASSERT_LT(th1, 45.0);  // it has swung well away from the start
  // The static stage holds the joint where it was: the bob is fully held,
  // so its equilibrium is that pose (the constraint tolerance, 1e-11).
  const Eigen::Quaterniond q1(y1[3], y1[4], y1[5], y1[6]), q2(y2[3], y2[4], y2[5], y2[6]);
  EXPECT_NEAR((position(y2) - p1).norm(), 0, 1e-10);
  EXPECT_NEAR(q1.angularDistance(q2), 0, 1e-10);
  const double spin_angle = q1.angularDistance(Eigen::Quaterniond::Identity());
  const Vec3 Mw = weight_moment(y2), M = r.vec(1, "pin.lock.moment");
  // The pose does not move: the reactions are exact but for kReaction.
  if (spherical) {
    EXPECT_NEAR((M + Mw).norm(), 0, kReaction * Mw.norm()) << M.transpose();
  } else {
    EXPECT_NEAR(r.after[1].at("pin.lock.reaction")[0], -Mw.y(), kReaction * Mw.norm());
    EXPECT_NEAR((M - Vec3(0, -Mw.y(), 0)).norm(), 0, kReaction * Mw.norm());
  }
  const auto [phi, moved] = drift(r, 0.5 + 1e-9, r.t, y2);
  std::printf("[locks] engage %s, then %s: held at %.6f deg (start 60, attitude turned %.4f rad), static moved "
              "%.1e m; lock moment %.9f N m (weight %.9f); then max |Phi| %.1e, moved %.1e m\n",
              joint, solver, th1, spin_angle, (position(y2) - p1).norm(), M.norm(), Mw.norm(), phi, moved);
  // Held, the exact solution stands still: the integrators move it only by
  // the constraint drift, which each keeps below 1e-9 (projection 1e-11;
  // idas and generalized_alpha solve Phi = 0 with the positions).
  EXPECT_LT(phi, 1e-9);
  EXPECT_LT(moved, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    Solvers, EngageHolds,
    testing::Combine(testing::Values("revolute", "spherical"),
                     testing::Values(R"({ "type": "rk4", "dt": 1e-3 })", R"({ "type": "dopri5" })",
                                     R"({ "type": "idas" })", R"({ "type": "generalized_alpha", "dt": 1e-3 })")),
    [](const testing::TestParamInfo<EngageHolds::ParamType>& info) {  // revolute_rk4, ...
      const std::string s = std::get<1>(info.param);
      const std::size_t a = s.find(": \"") + 3;
      return std::string(std::get<0>(info.param)) + "_" + s.substr(a, s.find('"', a) - a);
    });

// A dynamic stage engages a lock only where the joint is at rest (a moving
// joint would be stopped by an impact the stage cannot integrate): after a
// static stage it holds; after a swing it fails, naming the lock.
TEST(Locks, DynamicEngageNeedsTheJointAtRest) {
  {
    Staged r;
    run(r, pendulum("revolute", 30, 0, "\"released\"",
                    std::string(R"([ { "type": "static" }, { "type": "dynamic", "t_end": 0.2, "engage": ["pin.lock"], "solver": )") +
                        kRk4 + " } ]"));
    EXPECT_EQ(r.error, "");
  }
  Staged r;
  run(r, pendulum("revolute", 30, 0, "\"released\"",
                  std::string(R"([ { "type": "dynamic", "t_end": 0.2, "solver": )") + kRk4 +
                      R"( }, { "type": "dynamic", "t_end": 0.2, "engage": ["pin.lock"] } ])"));
  EXPECT_NE(r.error.find("engages 'pin.lock', which is moving at"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("static stage"), std::string::npos) << r.error;
}

TEST(Locks, BadLocksAreErrors) {
  const std::string stages = R"([ { "type": "static" } ])";
  std::string e = test::compile_errors(pendulum("revolute", 30, 0, "\"relesed\"", stages));
  EXPECT_NE(e.find("/joints/0/lock"), std::string::npos) << e;
  EXPECT_NE(e.find("\"released\""), std::string::npos) << e;
  // A fixed joint has nothing to lock: the key is unknown there.
  e = test::compile_errors(pendulum("fixed", 30, 0, "true", stages));
  EXPECT_NE(e.find("/joints/0/lock"), std::string::npos) << e;
  // A stage names a lock that the joint does not have.
  e = test::compile_errors(pendulum("revolute", 30, 0, "false", R"([ { "type": "static", "release": ["pin.lock"] } ])"));
  EXPECT_NE(e.find("/analysis/0/release/0"), std::string::npos) << e;
  EXPECT_NE(e.find("no joint or driver named 'pin.lock'"), std::string::npos) << e;
  // A point mass has no attitude for a spherical lock to hold.
  e = test::compile_errors(R"({ "bodies": [ { "name": "p", "type": "point_mass", "mass": 1, "position": [1, 0, 0] } ],
    "joints": [ { "name": "j", "type": "spherical", "body1": "ground", "body2": "p", "at": [1, 0, 0], "lock": true } ] })");
  EXPECT_NE(e.find("/joints/0/lock"), std::string::npos) << e;
  EXPECT_NE(e.find("point mass"), std::string::npos) << e;
}

class LockRows : public testing::TestWithParam<const char*> {};

// The lock's rows against differences of their own residual along a
// trajectory through a general pose (both bodies moving and accelerating,
// the joint far from its start): Phi' = J u (central difference) and
// Phi'' = J u' - gamma (second difference), u = (v, omega) world, with
// R(t) = Exp(t omega + t^2 alpha / 2) R0 (angular acceleration alpha at 0).
// The revolute's angle row holds where the joint's own rows do (its axis
// common to both bodies): there b turns with a, and about the axis by
// theta(t) = 0.8 + 0.6 t - 0.9 t^2 / 2, so omega_b = omega_a + z theta' and
// alpha_b = alpha_a + omega_a x z theta' + z theta''.
TEST_P(LockRows, AreTheDerivativesOfTheirResidual) {
  const std::string joint = GetParam();
  const bool revolute = joint == "revolute";
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  auto m = test::compile_ok(R"({ "bodies": [
      { "name": "a", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] },
      { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1], "position": [1, 0.5, -0.3] } ],
    "joints": [ { "name": "j", "type": ")" + joint + R"(", "body1": "a", "body2": "b", "at": [0.4, 0.2, 0.1])" +
                            (joint == "spherical" ? "" : R"(, "axis": [0.3, -0.5, 0.8])") + R"(, "lock": true } ] })");
  ASSERT_TRUE(m);
  const Constraint* c = m->find_constraint("j.lock");
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(m->body_index.at("a"), c->body1);
  const int n = c->rows();
  auto rot = [](const Vec3& v) {
    return v.norm() == 0 ? Mat3(Mat3::Identity()) : Mat3(Eigen::AngleAxisd(v.norm(), v.normalized()));
  };
  struct Traj { Vec3 r, v, a; Mat3 R; Vec3 w, alpha; };
  // Moved and turned from the build pose (body a at the origin, b at (1, 0.5, -0.3), both unturned).
  Traj mo[2] = {{Vec3(0.1, -0.2, 0.3), Vec3(0.5, 0.1, -0.4), Vec3(-1, 2, 0.5), rot(Vec3(0.3, -0.6, 0.9)),
                 Vec3(0.7, -0.2, 0.4), Vec3(1.5, -0.5, 2)},
                {Vec3(1.3, 0.2, -0.1), Vec3(-0.3, 0.6, 0.2), Vec3(0.4, -1, 1.5), rot(Vec3(-0.8, 0.4, 1.1)),
                 Vec3(-0.5, 0.9, 0.3), Vec3(-1, 0.7, 0.3)}};
  const double th0 = 0.8, thd = 0.6, thdd = -0.9;
  if (revolute) {
    const Vec3 z = mo[0].R * axis;
    mo[1].w = mo[0].w + z * thd;
    mo[1].alpha = mo[0].alpha + mo[0].w.cross(z) * thd + z * thdd;
  }
  auto rows_at = [&](double t, std::vector<ConstraintRow>& rows) {
    std::vector<BodyKin> kin(m->bodies.size());
    for (int i = 0; i < 2; ++i) {
      BodyKin& k = kin[m->body_index.at(i == 0 ? "a" : "b")];
      k.r = mo[i].r + t * mo[i].v + 0.5 * t * t * mo[i].a;
      k.R = rot(t * mo[i].w + 0.5 * t * t * mo[i].alpha) * mo[i].R;
      k.v = mo[i].v, k.w = mo[i].w;  // used at t = 0 only
    }
    if (revolute) kin[c->body2].R = kin[c->body1].R * rot(axis * (th0 + thd * t + 0.5 * thdd * t * t));
    rows.assign(n, ConstraintRow{});
    c->evaluate(EvalContext(0, kin.data()), rows.data());
  };
  const double h = 1e-4;
  std::vector<ConstraintRow> r0, rp, rm;
  rows_at(0, r0), rows_at(h, rp), rows_at(-h, rm);
  double worst_d = 0, worst_dd = 0;
  for (int k = 0; k < n; ++k) {
    double Ju = 0, Ja = 0;
    for (int s = 0; s < 2; ++s) {
      const Traj& M = mo[s];
      const double* J = s == 0 ? r0[k].J1 : r0[k].J2;
      for (int i = 0; i < 3; ++i) Ju += J[i] * M.v[i] + J[3 + i] * M.w[i], Ja += J[i] * M.a[i] + J[3 + i] * M.alpha[i];
    }
    const double d = (rp[k].phi - rm[k].phi) / (2 * h), dd = (rp[k].phi - 2 * r0[k].phi + rm[k].phi) / (h * h);
    worst_d = std::max(worst_d, std::abs(d - Ju));
    worst_dd = std::max(worst_dd, std::abs(dd - (Ja - r0[k].gamma)));
    // Central differences err by h^2/6 |Phi'''| (~1e-8 here) and the second
    // difference by round-off 4e-16/h^2 = 4e-8: 1e-6 leaves a margin of 25.
    EXPECT_NEAR(d, Ju, 1e-6) << joint << " row " << k;
    EXPECT_NEAR(dd, Ja - r0[k].gamma, 1e-6) << joint << " row " << k;
    EXPECT_GT(std::abs(r0[k].phi), 1e-3);  // a pose away from the start
  }
  std::printf("[locks] %s lock rows: |Phi' - J u| %.1e, |Phi'' - (J u' - gamma)| %.1e\n", joint.c_str(), worst_d, worst_dd);
}

INSTANTIATE_TEST_SUITE_P(Joints, LockRows, testing::Values("revolute", "prismatic", "spherical"));
