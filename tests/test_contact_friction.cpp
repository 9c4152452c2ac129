// `contact` friction per direction of the plane and in statics, against
// closed forms: a block on an inclined plane with friction along one axis
// only (free fall along the other, creep or Coulomb sliding along it), a
// block pushed at an angle across an elliptic law (the sliding direction and
// the friction force of maximal dissipation), the isotropic law bit for bit
// against its formula, and statics with static_friction (the sticking
// spring's displacement on a slope that holds, the note on one that does
// not).
#include <cmath>
#include <cstdio>

#include "elements/friction_law.hpp"
#include "engine/stages.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

constexpr double kG = 9.81, kMass = 10, kK = 1e6;
const double kDeg = M_PI / 180;

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

// The plane through the origin tilted theta about the world y axis (normal
// (-sin, 0, cos)); its x axis is `x_axis` (world) when given.
struct Slope {
  double theta;
  Vec3 n() const { return Vec3(-std::sin(theta), 0, std::cos(theta)); }
  // The default x axis: world x projected onto the plane (uphill); y = n x x (world y).
  Vec3 ex() const { return Vec3(std::cos(theta), 0, std::sin(theta)); }
  Vec3 ey() const { return n().cross(ex()); }
  // Gravity along the plane, per unit mass.
  Vec3 g_t() const {
    const Vec3 g(0, 0, -kG);
    return g - g.dot(n()) * n();
  }
  double N() const { return kMass * kG * std::cos(theta); }
};

// A point mass resting on the slope at its equilibrium depth, gravity -z.
// surface_extra goes into its `surface`, contact_extra into the contact.
std::string block_on(const Slope& s, const std::string& surface_extra, const std::string& contact_extra,
                     const std::string& analysis, const std::string& extra_forces = "", const Vec3& v0 = Vec3::Zero()) {
  const Vec3 x0 = -s.n() * (s.N() / kK);
  return R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "p", "type": "point_mass", "mass": 10, "position": )" + vec(x0) +
         R"(, "velocity": )" + vec(v0) + R"( } ],
    "forces": [ { "name": "c", "type": "contact", "body": "p", "points": [[0, 0, 0]],
                  "surface": { "normal": )" + vec(s.n()) + surface_extra + R"( }, "stiffness": 1e6, "damping": 2000)" +
         contact_extra + " }" + extra_forces + R"( ],
    "analysis": [ )" + analysis + " ] }";
}

Vec3 position(const std::vector<double>& y) { return Vec3(y[point_layout::r], y[point_layout::r + 1], y[point_layout::r + 2]); }
Vec3 velocity(const std::vector<double>& y) { return Vec3(y[point_layout::v], y[point_layout::v + 1], y[point_layout::v + 2]); }

const char* kRk4 = R"({ "type": "dynamic", "t_end": 1, "solver": { "type": "rk4", "dt": 2e-4 } })";

}  // namespace

TEST(ContactFriction, InclinedPlaneFrictionAlongXOnly) {
  // A 20 degree slope whose friction axis x is turned 30 degrees from
  // uphill: gravity pulls along both axes. Friction {"x": mu_x, "y": 0}
  // leaves y free, so the block falls along y with a_y = g_t . e_y exactly;
  // along x it creeps where mu_x N holds the pull (mu_x g cos > |g_t . e_x|),
  // at the regularised speed v_eps atanh(|g_t . e_x| / (mu_x g cos theta)),
  // and slides with a_x = g_t . e_x + mu_x g cos theta where it does not.
  const Slope s{20 * kDeg};
  const double phi = 30 * kDeg, v_eps = 1e-3;
  const Vec3 ex = std::cos(phi) * s.ex() + std::sin(phi) * s.ey(), ey = s.n().cross(ex);
  const double gx = s.g_t().dot(ex), gy = s.g_t().dot(ey);  // -2.906, -1.678 m/s^2
  for (double mu_x : {0.5, 0.2}) {
    auto m = test::compile_ok(block_on(s, R"(, "x_axis": )" + vec(ex), R"(, "friction": { "x": )" + num(mu_x) + R"(, "y": 0 })",
                                       kRk4));
    ASSERT_TRUE(m);
    const test::RunOutcome r = test::integrate(*m, 0.5);
    ASSERT_TRUE(r.result.ok) << r.result.message;
    ASSERT_EQ(r.rec.t.size(), 3u);
    const Vec3 x1 = position(r.rec.y.back()), v_half = velocity(r.rec.y[1]), v1 = velocity(r.rec.y.back());
    const Vec3 x0 = position(r.rec.y.front());
    // y: constant acceleration from rest, which RK4 integrates exactly:
    // round-off of ~1e-16 per step over 5000 steps; 1e-12 m leaves a margin.
    EXPECT_NEAR((x1 - x0).dot(ey), 0.5 * gy * 1.0, 1e-12);
    EXPECT_NEAR(v1.dot(ey), gy * 1.0, 1e-12);
    const double limit = mu_x * kG * std::cos(s.theta);
    if (limit > std::abs(gx)) {
      // Creep: the velocity relaxes at ~mu g cos / v_eps (1 - u^2) = 2700/s
      // to the law's fixed point, which RK4 keeps exactly; after 1 s only
      // round-off is left (1e-15 of g over the regularisation's slope).
      const double v_creep = v_eps * std::atanh(std::abs(gx) / limit);
      std::printf("mu_x %.2f: creep %.6e m/s, error %.2e; y: x error %.2e m, v error %.2e m/s\n", mu_x, v_creep,
                  v1.dot(ex) + v_creep, (x1 - x0).dot(ey) - 0.5 * gy, v1.dot(ey) - gy);
      EXPECT_NEAR(v1.dot(ex), -v_creep, 1e-12);
      EXPECT_NEAR(test::channel_value(*std::make_unique<System>(*m), "c.friction_utilisation", 1, r.rec.y.back())[0],
                  std::abs(gx) / limit, 1e-9);
    } else {
      // Sliding: beyond 0.5 s the speed is > 900 v_eps, tanh = 1 in doubles,
      // so the force is constant and RK4 exact again (round-off 1e-12).
      const double a_x = (v1 - v_half).dot(ex) / 0.5;
      std::printf("mu_x %.2f: a_x %.9f m/s^2, error %.2e; y: x error %.2e m, v error %.2e m/s\n", mu_x, gx + limit,
                  a_x - gx - limit, (x1 - x0).dot(ey) - 0.5 * gy, v1.dot(ey) - gy);
      EXPECT_NEAR(a_x, gx + limit, 1e-10);
    }
  }
}

namespace {
// A block on level ground, mu_x = 0.6, mu_y = 0.2 along world x and y,
// pushed by a constant horizontal force P at alpha = 30 degrees. The
// elliptic law's limit along alpha is F(alpha) = N / sqrt(cos^2/mu_x^2 +
// sin^2/mu_y^2), and the block slides along D^-2 P (maximal dissipation),
// here at 79 degrees, not along the push.
struct Push {
  double mu_x = 0.6, mu_y = 0.2, alpha = 30 * kDeg;
  double N() const { return kMass * kG; }
  Vec3 dir() const { return Vec3(std::cos(alpha), std::sin(alpha), 0); }
  double limit() const {
    return N() / std::hypot(std::cos(alpha) / mu_x, std::sin(alpha) / mu_y);
  }
  Vec3 slide_dir() const {
    return Vec3(std::cos(alpha) / (mu_x * mu_x), std::sin(alpha) / (mu_y * mu_y), 0).normalized();
  }
  std::string scene(double P, const Vec3& v0) const {
    const Slope flat{0};
    return block_on(flat, "", R"(, "friction": { "x": 0.6, "y": 0.2 })", kRk4,
                    R"(, { "name": "push", "type": "external", "body": "p", "force": )" + vec(P * dir()) + " }", v0);
  }
};
}  // namespace

TEST(ContactFriction, PushedAtAnAngleAcrossAnEllipticLaw) {
  const Push q;
  const double v_eps = 1e-3;
  {  // At the limit, sliding at 1 m/s along D^-2 P: the friction is -P exactly
     // (tanh(s/v_eps) = 1 in doubles, s ~ 280 v_eps), so the velocity stays.
    const Vec3 v0 = q.slide_dir();
    auto m = test::compile_ok(q.scene(q.limit(), v0));
    ASSERT_TRUE(m);
    const test::RunOutcome r = test::integrate(*m, 0.5);
    ASSERT_TRUE(r.result.ok) << r.result.message;
    const Vec3 v1 = velocity(r.rec.y.back());
    System sys(*m);
    const Vec3 f(test::channel_value(sys, "c.friction_force", 1, r.rec.y.back()).data());
    std::printf("limit push %.6f N at 30 deg: slides at %.4f deg, |v - v0| %.2e m/s, |f + P| %.2e N\n", q.limit(),
                std::atan2(v1.y(), v1.x()) / kDeg, (v1 - v0).norm(), (f + q.limit() * q.dir()).norm());
    // Round-off of the balance P + f (~1e-15 of 30 N) over 5000 steps of 2e-4 s / 10 kg.
    EXPECT_NEAR((v1 - v0).norm(), 0, 1e-12);
    EXPECT_NEAR((f + q.limit() * q.dir()).norm(), 0, 1e-12);
    EXPECT_NEAR(std::atan2(v1.y(), v1.x()) / kDeg, std::atan(9 * std::tan(q.alpha)) / kDeg, 1e-9);
  }
  {  // Half the limit, from rest: it creeps along D^-2 P, at the speed V where
     // tanh(A/c) = 1/2, A = V |D w| (w the unit slide direction), c = mu_x v_eps.
    auto m = test::compile_ok(q.scene(0.5 * q.limit(), Vec3::Zero()));
    ASSERT_TRUE(m);
    const test::RunOutcome r = test::integrate(*m, 0.5);
    ASSERT_TRUE(r.result.ok) << r.result.message;
    const Vec3 w = q.slide_dir();
    const double V = q.mu_x * v_eps * std::atanh(0.5) / std::hypot(q.mu_x * w.x(), q.mu_y * w.y());
    const Vec3 v1 = velocity(r.rec.y.back());
    std::printf("half push: creeps at %.6e m/s at %.4f deg, |v - V w| / V = %.2e\n", V, std::atan2(w.y(), w.x()) / kDeg,
                (v1 - V * w).norm() / V);
    // The creep's fixed point, reached after 1 s at rates above 1000/s (RK4
    // keeps fixed points exactly): round-off of the law near rest, 1e-12 of V.
    EXPECT_NEAR((v1 - V * w).norm(), 0, 1e-9 * V);
  }
  // Pure directions (friction_law.hpp): mu_x along x, mu_y along y (its
  // regularisation length v_eps mu_x / mu_y), free where mu is 0.
  for (double v : {1e-3, -0.3}) {
    const Friction2 fx = elliptic_friction(0.6, 0.2, {v, 0}, v_eps), fy = elliptic_friction(0.6, 0.2, {0, v}, v_eps);
    EXPECT_NEAR(fx.f.x(), -0.6 * std::tanh(v / v_eps), 1e-15);
    EXPECT_EQ(fx.f.y(), 0);
    EXPECT_NEAR(fy.f.y(), -0.2 * std::tanh(0.2 * v / (0.6 * v_eps)), 1e-15);
    EXPECT_EQ(fy.f.x(), 0);
    const Friction2 rail = elliptic_friction(0.5, 0, {2e-4, v}, v_eps);  // free along y however fast
    EXPECT_NEAR(rail.f.x(), -0.5 * std::tanh(2e-4 / v_eps), 1e-15);
    EXPECT_EQ(rail.f.y(), 0);
  }
}

TEST(ContactFriction, IsotropicLawBitForBit) {
  // A box touching at three points, sliding and turning: friction_force and
  // force equal mu N tanh(|v_t|/v_eps) against v_t, in the operations of
  // the law before friction per direction existed, for `friction: 0.3` and
  // for {"x": 0.3, "y": 0.3} and for an expression (0.6/2 is 0.3 in doubles).
  for (const char* friction : {"0.3", R"({ "x": 0.3, "y": 0.3 })", R"("=0.6/2")"}) {
    auto m = test::compile_ok(std::string(R"({ "gravity": [0, 0, 0],
      "bodies": [ { "name": "box", "type": "rigid", "mass": 10, "shape": { "box": [2, 2, 2] }, "position": [0, 0, 0.999],
                    "orientation": { "euler_zyx_deg": [10, 0.02, -0.03] },
                    "velocity": [1.3e-3, -0.7e-3, 1e-4], "angular_velocity": [1e-4, -2e-4, 3e-3] } ],
      "forces": [ { "name": "c", "type": "contact", "body": "box", "points": [[1, 1, -1], [-1, 1, -1], [1, -1, -1], [0, 0, 1]],
                    "surface": { "body": "ground" }, "stiffness": 1e6, "damping": 100, "friction": )") + friction + R"(, "friction_velocity": 1e-3 } ] })");
    ASSERT_TRUE(m);
    System sys(*m);
    const std::vector<double> y = sys.initial_state();
    const Vec3 F(test::channel_value(sys, "c.force", 0, y).data()), Ff(test::channel_value(sys, "c.friction_force", 0, y).data());
    const BodyKin& k = sys.workspace().kin[m->body_index.at("box")];
    const Vec3 n = Vec3::UnitZ();
    Vec3 total = Vec3::Zero(), friction = Vec3::Zero();
    int touching = 0;
    for (const Vec3& p : {Vec3(1, 1, -1), Vec3(-1, 1, -1), Vec3(1, -1, -1), Vec3(0, 0, 1)}) {
      const Vec3 x = k.r + k.R * p;
      const double pen = -n.dot(x - Vec3::Zero());
      if (pen <= 0) continue;
      const Vec3 vrel = (k.v + k.w.cross(x - k.r)) - (Vec3::Zero() + Vec3::Zero().cross(x - Vec3::Zero()));
      const double vn = vrel.dot(n), N = std::max(0.0, 1e6 * pen - 100 * vn);
      const Vec3 vt = vrel - vn * n;
      const double s = vt.norm();
      const Vec3 Ft = -0.3 * N * std::tanh(s / 1e-3) * vt / s;
      total += N * n + Ft, friction += Ft, ++touching;
    }
    ASSERT_EQ(touching, 3);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(F[i], total[i]) << friction;
      EXPECT_EQ(Ff[i], friction[i]) << friction;
    }
  }
}

namespace {
std::string static_slope(const Slope& s, const std::string& friction, bool downhill_along_y = false) {
  // Downhill is -e_x of the slope; turned 90 degrees, x_axis = e_y puts it along -y.
  const std::string axis = downhill_along_y ? R"(, "x_axis": )" + vec(s.ey()) : "";
  return block_on(s, axis, R"(, "static_friction": true, "friction": )" + friction,
                  R"({ "type": "static", "tolerance": 1e-10 })");
}
}  // namespace

TEST(ContactFriction, StaticsHoldOnASlopeBelowTheFrictionAngle) {
  // tan 20 deg = 0.364 < mu = 0.5: the sticking spring holds the block where
  // mu N tanh(d / stick_length) = m g sin theta, d = 1e-4 m atanh(tan/mu)
  // down the slope from where the stage began; the normal depth is m g cos / k.
  const Slope s{20 * kDeg};
  for (const char* friction : {"0.5", R"({ "x": 0.5, "y": 0 })"}) {  // the rail's x along the slope holds too
    auto m = test::compile_ok(static_slope(s, friction));
    ASSERT_TRUE(m);
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    const Vec3 x0 = position(y);
    double t = 0;
    ASSERT_EQ(test::run_stages(*m, sys, y, t), "");
    const Vec3 d = position(y) - x0;
    const double d_expected = 1e-4 * std::atanh(std::tan(s.theta) / 0.5);
    const Vec3 f(test::channel_value(sys, "c.friction_force", t, y).data());
    std::printf("static hold (%s): slid %.6e m, error %.2e m (across %.1e, normal %.1e); friction error %.2e N\n",
                friction, d_expected, -d.dot(s.ex()) - d_expected, d.dot(s.ey()), d.dot(s.n()),
                f.dot(s.ex()) - kMass * kG * std::sin(s.theta));
    // Residual <= 1e-10 of the weight (98 N): 1e-8 N over the sticking
    // spring's tangent mu N (1 - u^2) / 1e-4 = 2.1e5 N/m is 5e-14 m, and
    // over the normal k, 1e-14 m; 1e-12 m leaves round-off room.
    EXPECT_NEAR(-d.dot(s.ex()), d_expected, 1e-12);
    EXPECT_NEAR(d.dot(s.ey()), 0, 1e-12);
    EXPECT_NEAR(d.dot(s.n()), 0, 1e-12);  // started at its normal depth
    EXPECT_NEAR(f.dot(s.ex()), kMass * kG * std::sin(s.theta), 1e-7);
    EXPECT_EQ(test::channel_value(sys, "c.points_sliding", t, y)[0], 0);
  }
}

TEST(ContactFriction, StaticsReportSlidingAboveTheFrictionAngle) {
  // tan 20 deg = 0.364 > mu = 0.3: no equilibrium, and the stage's message
  // says that the contact slides. A rail free along the slope (friction
  // along x only, x across the slope) holds nothing along it either: the
  // stage names the body and the direction.
  const Slope s{20 * kDeg};
  for (auto [friction, along_y] : {std::pair<const char*, bool>{"0.3", false}, {R"({ "x": 0.5, "y": 0 })", true}}) {
    auto m = test::compile_ok(static_slope(s, friction, along_y));
    ASSERT_TRUE(m);
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    double t = 0;
    const std::string msg = test::run_stages(*m, sys, y, t);
    std::printf("static slide (%s): %s\n", friction, msg.c_str());
    EXPECT_NE(msg.find("no equilibrium"), std::string::npos) << msg;
    const char* cause = along_y ? "nothing holds body 'p' moving along" : "contact 'c': 1 of 1 points in contact slide";
    EXPECT_NE(msg.find(cause), std::string::npos) << msg;
  }
}

TEST(ContactFriction, StaticsNoteAPointSlidingOntoAStop) {
  // mu = 0.3 < tan 20 deg, but a wall 1 mm down the slope stops the block:
  // an equilibrium with the friction at its limit (1 mm = 10 stick lengths:
  // tanh 10 = 1 - 4e-9), the wall taking m g (sin - 0.3 cos) = 5.90 N, and
  // the stage's notes saying that the contact slides.
  const Slope s{20 * kDeg};
  const Vec3 wall = -1e-3 * s.ex();  // a point of the wall, whose normal is uphill
  auto m = test::compile_ok(block_on(s, "", R"(, "static_friction": true, "friction": 0.3 },
      { "name": "wall", "type": "contact", "body": "p", "points": [[0, 0, 0]],
        "surface": { "point": )" + vec(wall) + R"(, "normal": )" + vec(s.ex()) + R"( }, "stiffness": 1e6)",
                                     R"({ "type": "static", "tolerance": 1e-10 })"));
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  test::Recorder sink;
  std::vector<std::string> notes;
  const std::string msg = offdyn::run_stages(*m, sys, y, t, sink, [&](const Stage&, const StageOutcome& o) {
    notes = o.statics.notes;
  });
  ASSERT_EQ(msg, "");
  const double wall_force = test::channel_value(sys, "wall.normal_force", t, y)[0];
  const double expected = kMass * kG * (std::sin(s.theta) - 0.3 * std::cos(s.theta));
  std::string all;
  for (const auto& n : notes) all += n + "\n";
  std::printf("stop: wall %.6f N, error %.2e N; notes:\n%s", expected, wall_force - expected, all.c_str());
  // The friction short of its limit by 4e-9 of 27.7 N = 1e-7 N, and the residual 1e-8 N.
  EXPECT_NEAR(wall_force, expected, 3e-7);
  EXPECT_NE(all.find("contact 'c': 1 of 1 points in contact slide"), std::string::npos) << all;
  EXPECT_EQ(all.find("contact 'wall'"), std::string::npos) << all;  // no friction there: nothing to say
}

TEST(ContactFriction, BadFrictionIsReportedWithItsPointer) {
  auto errors = [](const std::string& friction, const std::string& surface = "") {
    return test::compile_errors(R"({ "bodies": [ { "name": "p", "type": "point_mass", "mass": 1 } ],
      "forces": [ { "name": "c", "type": "contact", "body": "p", "points": [[0, 0, 0]],
                    "surface": { "normal": [0, 0, 1])" + surface + R"( }, "stiffness": 1e6, "friction": )" + friction + " } ] }");
  };
  std::string e = errors(R"("slippery")");
  EXPECT_NE(e.find("/forces/0/friction"), std::string::npos) << e;
  EXPECT_NE(e.find("{\"x\": mu_x, \"y\": mu_y}"), std::string::npos) << e;
  e = errors("-0.1");
  EXPECT_NE(e.find("/forces/0/friction: value out of range"), std::string::npos) << e;
  e = errors(R"({ "x": -1, "y": 0 })");
  EXPECT_NE(e.find("/forces/0/friction/x: value out of range"), std::string::npos) << e;
  e = errors(R"({ "x": 0.1 })");
  EXPECT_NE(e.find("/forces/0/friction: friction needs 'y'"), std::string::npos) << e;
  e = errors(R"({ "x": 0.1, "y": 0, "z": 0.2 })");
  EXPECT_NE(e.find("/forces/0/friction/z: unknown key 'z'"), std::string::npos) << e;
  e = errors(R"({ "x": 0.1, "y": 0 })", R"(, "x_axis": [0, 0, 2])");
  EXPECT_NE(e.find("/forces/0/surface/x_axis: x_axis is zero or along the normal"), std::string::npos) << e;
}

TEST(ContactFriction, DefaultAxesOfAWall) {
  // A wall facing +x: the surface body's x axis is along the normal, so the
  // plane's x axis is its y axis (projected), and y = normal x x = z.
  // Sliding down the wall (-z) meets mu_y N, sideways (+y) mu_x N, both
  // saturated at 1 m/s: tanh(1000), and tanh(200) along z, whose
  // regularisation speed is v_eps mu_x/mu_y: 1 in doubles.
  for (const Vec3& v : {Vec3(0, 0, -1), Vec3(0, 1, 0)}) {
    auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
      "bodies": [ { "name": "p", "type": "point_mass", "mass": 1, "position": [-1e-3, 0, 0], "velocity": )" + vec(v) + R"( } ],
      "forces": [ { "name": "c", "type": "contact", "body": "p", "points": [[0, 0, 0]],
                    "surface": { "normal": [1, 0, 0] }, "stiffness": 1e5, "friction": { "x": 0.5, "y": 0.1 } } ] })");
    ASSERT_TRUE(m);
    System sys(*m);
    const std::vector<double> y = sys.initial_state();
    const Vec3 f(test::channel_value(sys, "c.friction_force", 0, y).data());
    const double N = test::channel_value(sys, "c.normal_force", 0, y)[0];  // 1e5 * 1e-3 = 100 N
    const double mu = v.z() != 0 ? 0.1 : 0.5;
    EXPECT_NEAR(N, 100, 1e-9);
    EXPECT_NEAR((f + mu * N * v).norm(), 0, 1e-12) << f.transpose();
  }
}
