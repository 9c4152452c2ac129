// Loads from the sea: Morison drag, inertia, added mass and buoyancy (V8,
// V11, a cylinder crossing the surface), seabed contact and wind.
#include <cmath>
#include <cstdio>

#include "modules/sea/waves.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

constexpr double kG = 9.81, kRho = 1025;

// First-order linear interpolation of the record at which x crosses `level` upwards.
std::vector<double> upcrossings(const test::Recorder& r, int k, double level) {
  std::vector<double> out;
  for (std::size_t i = 1; i < r.t.size(); ++i) {
    const double a = r.y[i - 1][k] - level, b = r.y[i][k] - level;
    if (a < 0 && b >= 0) out.push_back(r.t[i - 1] + (r.t[i] - r.t[i - 1]) * a / (a - b));
  }
  return out;
}

}  // namespace

// ---- V8: drag in a current ------------------------------------------------------

TEST(V8_Drag, FixedCylinderInUniformCurrent) {
  // Vertical cylinder D = 1 m from z = -20 to -10 on the ground, U = 1.5 m/s:
  // F = 1/2 rho Cd D L U^2 exactly (uniform flow, no acceleration).
  auto m = test::compile_ok(R"({ "environment": { "water": { "density": 1025, "depth": 100 },
      "current": { "speed": 1.5, "direction_deg": 0 } },
    "forces": [ { "name": "leg", "type": "morison", "body": "ground", "from": [0, 0, -20], "to": [0, 0, -10],
                  "diameter": 1.0, "cd_normal": 1.2, "buoyancy": false } ] })");
  System sys(*m);
  const auto F = test::channel_value(sys, "leg.force", 0, sys.initial_state());
  EXPECT_NEAR(F[0], 0.5 * kRho * 1.2 * 1.0 * 10 * 1.5 * 1.5, 1e-9);
  EXPECT_NEAR(F[1], 0, 1e-12);
  EXPECT_NEAR(F[2], 0, 1e-12);
}

TEST(V8_Drag, ShearedCurrentConvergesWithSegments) {
  // Linear profile U(z) = 1 + 0.05 z on z in [-20, 0]: the drag is the
  // integral of U^2; the midpoint rule errs by (dz^2/12) * int (U^2)'' / 2.
  const double exact = 0.5 * kRho * 1.0 * 1.0 * [] {
    double s = 0;  // int_{-20}^{0} (1 + 0.05 z)^2 dz = 20/3 * (1 + 0 + 0) ... analytic:
    // (1/(3*0.05)) [(1+0.05 z)^3] from -20 to 0 = (1 - 0) / 0.15
    s = 1.0 / 0.15;
    return s;
  }();
  double prev = 0;
  for (int n : {2, 4, 8, 16}) {
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "depth": 40 },
        "current": { "profile": [[0, 1.0], [-20, 0.0], [-40, 0.0]] } },
      "forces": [ { "name": "leg", "type": "morison", "body": "ground", "from": [0, 0, -20], "to": [0, 0, 0],
                    "diameter": 1.0, "cd_normal": 1.0, "buoyancy": false, "segments": %d } ] })JSON", n);
    auto m = test::compile_ok(buf);
    System sys(*m);
    const double err = std::abs(test::channel_value(sys, "leg.force", 0, sys.initial_state())[0] - exact);
    // int (U^2)'' = 2 * 0.05^2 * 20 = 0.1; midpoint error = h^2/24 * 0.1 * 1/2 rho D Cd.
    const double h = 20.0 / n;
    EXPECT_NEAR(err, 0.5 * kRho * h * h / 24 * 0.1, 1e-9 * exact) << n;
    if (prev > 0) {
      EXPECT_NEAR(prev / err, 4.0, 1e-6);
    }
    prev = err;
  }
}

TEST(V8_Drag, SinkingCylinderReachesTerminalVelocityWithAddedMass) {
  // Horizontal cylinder D = 0.5, L = 2 (V = 0.3927 m^3) of mass 800 kg sinking
  // in still deep water: terminal speed from (m - rho V) g = 1/2 rho Cd D L v^2,
  // initial acceleration (m - rho V) g / (m + Ca rho V): the added mass is in
  // the mass matrix, so it slows the start but not the terminal speed.
  const double D = 0.5, L = 2, V = M_PI * D * D / 4 * L, m = 800, cd = 1.2, ca = 1.0;
  const double vt = std::sqrt((m - kRho * V) * kG / (0.5 * kRho * cd * D * L));
  const double a0 = (m - kRho * V) * kG / (m + ca * kRho * V);
  for (const char* solver : {R"({ "type": "dopri5", "rtol": 1e-9, "atol": 1e-11 })",
                             R"({ "type": "generalized_alpha", "dt": 0.005, "rho_inf": 0.8 })"}) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "density": 1025 } },
      "bodies": [ { "name": "c", "type": "point_mass", "mass": %g, "position": [0, 0, -10] } ],
      "forces": [ { "name": "h", "type": "morison", "body": "c", "from": [-1, 0, 0], "to": [1, 0, 0],
                    "diameter": 0.5, "cd_normal": %g, "ca_normal": %g, "segments": 4 } ],
      "analysis": [ { "type": "dynamic", "t_end": 60, "solver": %s } ] })JSON", m, cd, ca, solver);
    auto model = test::compile_ok(buf);
    System sys(*model);
    std::vector<double> y = sys.initial_state(), yd(y.size());
    sys.rhs(0, y.data(), yd.data());
    EXPECT_NEAR(yd[5], -a0, 1e-12 * a0) << solver;
    const auto r = test::integrate(*model, 0.5);
    ASSERT_TRUE(r.result.ok);
    // After 60 s (~30 time constants v_t/g') the approach is complete to 1e-9;
    // the integrators are accurate to 1e-6 relative here.
    std::printf("V8 terminal velocity %s: %.8f m/s vs %.8f\n", solver, -r.rec.y.back()[5], vt);
    EXPECT_NEAR(r.rec.y.back()[5] / -vt, 1.0, 1e-5) << solver;
  }
}

// ---- V11: floating box -----------------------------------------------------------

namespace {

// A 2 m x 2 m column 4 m tall (area A = 4), mass rho A * 1.5: draft 1.5 m,
// released 5 cm below its equilibrium.
std::string box_scene(const std::string& solver, double ca_axial, const std::string& analysis_extra = "") {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "density": 1025, "depth": 100 } },
    "bodies": [ { "name": "box", "type": "point_mass", "mass": 6150, "position": [0, 0, %.17g] } ],
    "forces": [ { "name": "hull", "type": "morison", "body": "box", "from": [0, 0, -2], "to": [0, 0, 2],
                  "diameter": 2.2568, "area": 4, "cd_normal": 0, "ca_normal": 0, "ca_tangential": %g,
                  "segments": 8 } ],
    "analysis": [ %s { "type": "dynamic", "t_end": 40, "solver": %s } ] })JSON",
                2 - 1.5 - 0.05, ca_axial, analysis_extra.c_str(), solver.c_str());
  return buf;
}

}  // namespace

TEST(V11_FloatingBox, EquilibriumDraft) {
  auto m = test::compile_ok(box_scene(R"({ "type": "dopri5" })", 0));
  System sys(*m);
  auto y = sys.initial_state();
  y[2] = 0.5;  // centre 0.5 m above the surface: bottom at -1.5 = the draft m / (rho A)
  std::vector<double> f(sys.velocity_size());
  sys.static_forces(0, y.data(), f.data());
  EXPECT_NEAR(f[2], 0, 1e-9 * 6150 * kG);
  EXPECT_NEAR(test::channel_value(sys, "hull.buoyancy", 0, y)[0], 6150 * kG, 1e-9);
  EXPECT_NEAR(test::channel_value(sys, "hull.wet_length", 0, y)[0], 1.5, 1e-12);
}

TEST(V11_FloatingBox, HeavePeriodWithAndWithoutAddedMass) {
  // T = 2 pi sqrt((m + ma) / (rho g A)); ma = ca rho A draft (fixed at the
  // equilibrium draft to first order in the 5 cm amplitude, whose second-order
  // effect on T is ~(0.05/1.5)^2 / 8 ~ 1e-4).
  for (double ca : {0.0, 0.5})
    for (const char* solver : {R"({ "type": "dopri5", "rtol": 1e-10, "atol": 1e-12 })",
                               R"({ "type": "generalized_alpha", "dt": 0.002, "rho_inf": 1.0 })"}) {
      auto m = test::compile_ok(box_scene(solver, ca));
      const auto r = test::integrate(*m, 0.01);
      ASSERT_TRUE(r.result.ok);
      const auto up = upcrossings(r.rec, 2, 0.5);
      ASSERT_GE(up.size(), 4u);
      const double T = (up.back() - up.front()) / (up.size() - 1);
      const double ma = ca * kRho * 4 * 1.5;
      const double T_ref = 2 * M_PI * std::sqrt((6150 + ma) / (kRho * kG * 4));
      std::printf("V11 heave period ca %.1f %s: %.5f s vs %.5f s\n", ca, solver, T, T_ref);
      EXPECT_NEAR(T / T_ref, 1.0, 1e-3) << "ca " << ca << " " << solver;
    }
}

TEST(V11_FloatingBox, StaticStageFindsTheDraft) {
  auto m = test::compile_ok(box_scene(R"({ "type": "dopri5" })", 0, R"({ "type": "static" },)"));
  ASSERT_EQ(m->stages.size(), 2u);
  System sys(*m);
  auto y = sys.initial_state();
  const StaticResult res = test::solve_static(*m, sys, y);
  ASSERT_TRUE(res.ok) << res.message;
  EXPECT_NEAR(y[2], 0.5, 1e-6);  // tolerance 1e-6 of the weight on a spring rho g A
}

// ---- Buoyancy through the surface ---------------------------------------------

TEST(Buoyancy, CylinderCrossingTheSurfaceMatchesTheClippedVolume) {
  // Inclined cylinder from (0, 0, -3) to (4, 0, 1), D = 0.4: the horizontal
  // plane z = 0 cuts it away from the end caps, so the submerged volume is
  // exactly A times the wet axial length 3/4 * 4 sqrt(2) m, its centroid halfway
  // along the wet part; in an Airy crest (eta = 0.5 at x = 3) the cut moves up.
  const double A = M_PI * 0.04, wet = 0.75 * 4 * std::sqrt(2.0);
  auto m = test::compile_ok(R"({ "environment": { "water": { "depth": 50 } },
    "forces": [ { "name": "c", "type": "morison", "body": "ground", "from": [0, 0, -3], "to": [4, 0, 1],
                  "diameter": 0.4, "cd_normal": 0, "ca_normal": 0, "segments": 7 } ] })");
  System sys(*m);
  const auto y = sys.initial_state();
  EXPECT_NEAR(test::channel_value(sys, "c.wet_length", 0, y)[0], wet, 1e-12);
  EXPECT_NEAR(test::channel_value(sys, "c.buoyancy", 0, y)[0], kRho * kG * A * wet, 1e-8);
  // Vertical cylinder in a long wave: wet length = draft + eta at its axis.
  auto w = test::compile_ok(R"({ "environment": { "water": { "depth": 50 },
      "waves": { "type": "airy", "height": 1, "period": 12 } },
    "forces": [ { "name": "c", "type": "morison", "body": "ground", "from": [0, 0, -3], "to": [0, 0, 2],
                  "diameter": 0.4, "cd_normal": 0, "ca_normal": 0, "segments": 5 } ] })");
  System ws(*w);
  EXPECT_NEAR(test::channel_value(ws, "c.wet_length", 0, ws.initial_state())[0], 3.5, 1e-12);
  EXPECT_NEAR(test::channel_value(ws, "c.wet_length", 3, ws.initial_state())[0], 3.0, 1e-9);
}

TEST(Morison, InertiaInAnAiryWave) {
  // A small fixed vertical cylinder (D = 0.1 m, z in [-12, -8]) in an Airy wave
  // at t = T/4, where the horizontal velocity is zero and the acceleration
  // largest: F = rho V (1 + Ca) a (no drag), integrated over the length.
  auto m = test::compile_ok(R"({ "environment": { "water": { "depth": 50 },
      "waves": { "type": "airy", "height": 2, "period": 8 } },
    "forces": [ { "name": "c", "type": "morison", "body": "ground", "from": [0, 0, -12], "to": [0, 0, -8],
                  "diameter": 0.1, "cd_normal": 1.0, "ca_normal": 1.0, "buoyancy": false, "segments": 40 } ] })");
  System sys(*m);
  const double w = 2 * M_PI / 8, d = 50, k = wavenumber(w, d, kG), A = M_PI * 0.01 / 4;
  // integral of -a w^2 cosh(k(z+d))/sinh(kd) dz over [-12, -8]
  const double integral = -w * w * (std::sinh(k * 42) - std::sinh(k * 38)) / (k * std::sinh(k * d));
  const double exact = kRho * A * 2.0 * integral;
  const auto F = test::channel_value(sys, "c.force", 2.0, sys.initial_state());
  // Midpoint rule over 40 segments of 0.1 m: relative error (k h)^2 / 24 ~ 4e-6.
  EXPECT_NEAR(F[0] / exact, 1.0, 1e-5);
}

TEST(Morison, RotationalAddedMassOfAnOffsetCylinder) {
  // A rigid body (m = 500 kg, Izz = 100 kg m^2) carrying a submerged cylinder
  // along its x axis from s = 0 to L = 4 m (D = 0.5, Ca = 1, N = 8 segments),
  // with a torque tau about z and no other load (neutral: weight = buoyancy
  // is not needed: gravity off). Sway and yaw couple through the added mass:
  //   [m + ma, ma c; ma c, Izz + ma2] [a_y; alpha_z] = [0; tau]
  // with ma = rho A Ca L, ma c = rho A Ca sum(l s), ma2 = rho A Ca sum(l s^2),
  // the sums over segment centres (midpoint rule, as the element integrates).
  const double D = 0.5, L = 4, N = 8, tau = 1000, m = 500, I = 100;
  const double h = L / N, A = M_PI * D * D / 4, c = kRho * A;
  double S0 = 0, S1 = 0, S2 = 0;
  for (int i = 0; i < N; ++i) {
    const double si = (i + 0.5) * h;
    S0 += h, S1 += h * si, S2 += h * si * si;
  }
  Eigen::Matrix2d M;
  M << m + c * S0, c * S1, c * S1, I + c * S2;
  const Eigen::Vector2d acc = M.inverse() * Eigen::Vector2d(0, tau);
  auto model = test::compile_ok(R"({ "gravity": [0, 0, 0], "environment": { "water": { "density": 1025 } },
    "bodies": [ { "name": "b", "type": "rigid", "mass": 500, "inertia": [100, 100, 100], "position": [0, 0, -10] } ],
    "forces": [ { "name": "cyl", "type": "morison", "body": "b", "from": [0, 0, 0], "to": [4, 0, 0], "diameter": 0.5,
                  "cd_normal": 0, "ca_normal": 1, "segments": 8 },
                { "name": "t", "type": "external", "body": "b", "moment": [0, 0, 1000] } ] })");
  System sys(*model);
  auto y = sys.initial_state();
  std::vector<double> yd(y.size());
  sys.rhs(0, y.data(), yd.data());
  EXPECT_NEAR(yd[8], acc[0], 1e-12 * std::abs(acc[0]));   // v_y'
  EXPECT_NEAR(yd[12], acc[1], 1e-12 * std::abs(acc[1]));  // omega_z' (body axes = world here)
  EXPECT_NEAR(yd[7], 0, 1e-15);                           // no surge: the axial Ca is 0
}

TEST(Morison, SubmergedBlockInBodyAxesMatchesTheWorldPath) {
  // A fully submerged cylinder adds its added mass as a block fixed in the
  // body (computed once, AddedMass::add_body); one that pierces the surface
  // is integrated over its wet part in world axes. A turned body with an
  // offset, tilted cylinder whose top end is 1e-7 m below the surface takes
  // the first path; raised by 2e-7 m (top 1e-7 m above) it takes the second,
  // with a wet length shorter by ~1e-7 m / sin(tilt) of 2.2 m. Both must give
  // the same accelerations under the same load to that relative 1e-7 (the
  // tolerance 2e-6 allows for the lever arms of the missing sliver).
  auto scene = [](double z) {
    char buf[1600];
    std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, 0], "environment": { "water": { "density": 1025 } },
      "bodies": [ { "name": "b", "type": "rigid", "mass": 800, "inertia": [120, 300, 250], "position": [1, 2, %.9f],
                    "orientation": { "euler_zyx_deg": [30, -20, 15] }, "velocity": [0.3, -0.2, 0.1] } ],
      "forces": [ { "name": "cyl", "type": "morison", "body": "b", "from": [0.3, 0.2, -0.1], "to": [2.3, -0.5, 0.4],
                    "diameter": 0.4, "cd_normal": 0, "ca_normal": 1, "ca_tangential": 0.2, "segments": 6,
                    "buoyancy": false },
                  { "name": "t", "type": "external", "body": "b", "force": [100, -50, 80], "moment": [300, 200, -400] } ] })JSON", z);
    return std::string(buf);
  };
  // The top end's height above the origin: R * to (turned by yaw 30, pitch -20, roll 15).
  auto top_height = [](const System& sys) {
    const BodyKin& k = sys.workspace().kin[1];
    const Vec3 a = k.R * Vec3(0.3, 0.2, -0.1), b = k.R * Vec3(2.3, -0.5, 0.4);
    return std::max(a.z(), b.z());
  };
  auto m0 = test::compile_ok(scene(0));
  System s0(*m0);
  auto y0 = s0.initial_state();
  std::vector<double> yd(y0.size());
  s0.rhs(0, y0.data(), yd.data());
  const double zc = -top_height(s0);  // body height that puts the top end at the surface
  std::vector<double> acc[2];
  for (int i = 0; i < 2; ++i) {
    auto m = test::compile_ok(scene(zc + (i == 0 ? -1e-7 : 1e-7)));
    System sys(*m);
    auto y = sys.initial_state();
    std::vector<double> ydot(y.size());
    sys.rhs(0, y.data(), ydot.data());
    const auto wet = test::channel_value(sys, "cyl.wet_length", 0, y);
    if (i == 0) EXPECT_DOUBLE_EQ(wet[0], std::sqrt(4.0 + 0.49 + 0.25));
    if (i == 1) EXPECT_LT(wet[0], std::sqrt(4.0 + 0.49 + 0.25));
    acc[i] = ydot;
  }
  double scale = 0, diff = 0;
  for (std::size_t j = 0; j < acc[0].size(); ++j)
    scale = std::max(scale, std::abs(acc[0][j])), diff = std::max(diff, std::abs(acc[0][j] - acc[1][j]));
  EXPECT_LT(diff, 2e-6 * scale) << diff << " of " << scale;
  EXPECT_GT(scale, 0.1);
}

// ---- Seabed ----------------------------------------------------------------------

namespace {

std::string bed_scene(double fx, double fy) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "depth": 100 },
      "seabed": { "stiffness": 1e5, "damping": 2e3, "friction": { "axial": 0.2, "lateral": 0.5 },
                  "slip_velocity": 0.001 } },
    "bodies": [ { "name": "p", "type": "point_mass", "mass": 100, "position": [0, 0, -99.99] } ],
    "forces": [ { "name": "bed", "type": "seabed", "body": "p", "points": [[0, 0, 0]], "length": 2, "axis": [1, 0, 0] },
                { "name": "push", "type": "external", "body": "p", "force": [%g, %g, 0] } ],
    "analysis": [ { "type": "dynamic", "t_end": 10, "solver": { "type": "dopri5", "rtol": 1e-9, "atol": 1e-11 } } ] })JSON",
                fx, fy);
  return buf;
}

}  // namespace

TEST(Seabed, PenetrationAndAnisotropicFriction) {
  // Resting: penetration m g / (k l) = 981 / 2e5, plus half the 0.1 mm smooth start.
  const double W = 100 * kG;
  {
    auto m = test::compile_ok(bed_scene(0, 0));
    const auto r = test::integrate(*m, 0.1);
    ASSERT_TRUE(r.result.ok);
    // The spring starts C1 over 0.1 mm: beyond it k (delta - 0.05 mm).
    EXPECT_NEAR(-100 - r.rec.y.back()[2], W / 2e5 + 0.5e-4, 1e-8);
  }
  // Pushed along the axis with 1.5 mu_a N: slides at (F - mu_a N)/m = 0.1 g... ;
  // across with 1.5 mu_l N likewise with mu_l; below mu N it creeps only at the
  // regularisation speed (F / (mu N) * v_slip).
  struct Case { double fx, fy, accel_x, accel_y; };
  for (const Case& c : {Case{1.5 * 0.2 * W, 0, 0.5 * 0.2 * kG, 0}, Case{0, 1.5 * 0.5 * W, 0, 0.5 * 0.5 * kG}}) {
    auto m = test::compile_ok(bed_scene(c.fx, c.fy));
    const auto r = test::integrate(*m, 0.1);
    ASSERT_TRUE(r.result.ok);
    // Speed at 10 s from the acceleration; regularisation removes mu N v_slip/v ~ 1e-4 of it.
    EXPECT_NEAR(r.rec.y.back()[3], c.accel_x * 10, 2e-3 * (c.accel_x * 10 + 1e-3));
    EXPECT_NEAR(r.rec.y.back()[4], c.accel_y * 10, 2e-3 * (c.accel_y * 10 + 1e-3));
  }
  {
    auto m = test::compile_ok(bed_scene(0.5 * 0.2 * W, 0));
    const auto r = test::integrate(*m, 0.1);
    EXPECT_NEAR(r.rec.y.back()[3], 0.5 * 0.001 / std::sqrt(1 - 0.25), 1e-4);  // F/N = mu v/sqrt(v^2+vs^2)
  }
}

TEST(Seabed, NeedsADepthAndAStiffness) {
  const std::string e = test::compile_errors(R"({
    "bodies": [ { "name": "p", "type": "point_mass", "mass": 1 } ],
    "forces": [ { "name": "bed", "type": "seabed", "body": "p", "points": [[0, 0, 0]] } ] })");
  EXPECT_NE(e.find("/forces/0: the seabed needs a finite water depth"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/0/stiffness: the seabed has no stiffness"), std::string::npos) << e;
}

// ---- Wind --------------------------------------------------------------------------

TEST(Wind, DragOnAProjectedArea) {
  // 20 m/s going to +y, Cd A = 1.1 * 30 m^2: F = 1/2 rho_air Cd A U^2 along +y;
  // with a 1/7 power law at 40 m height the speed is 20 * 4^(1/7).
  auto m = test::compile_ok(R"({ "environment": { "wind": { "speed": 20, "direction_deg": 90 } },
    "forces": [ { "name": "w", "type": "wind", "body": "ground", "point": [0, 0, 10], "area": 30, "cd": 1.1 } ] })");
  System sys(*m);
  const auto F = test::channel_value(sys, "w.force", 0, sys.initial_state());
  EXPECT_NEAR(F[0], 0, 1e-9);
  EXPECT_NEAR(F[1], 0.5 * 1.225 * 1.1 * 30 * 400, 1e-9);
  auto p = test::compile_ok(R"({ "environment": { "wind": { "speed": 20, "exponent": 0.142857142857142857 } },
    "forces": [ { "name": "w", "type": "wind", "body": "ground", "point": [0, 0, 40], "area": 1 } ] })");
  System ps(*p);
  EXPECT_NEAR(test::channel_value(ps, "w.speed", 0, ps.initial_state())[0], 20 * std::pow(4.0, 1.0 / 7), 1e-12);
}

TEST(Morison, CentripetalAddedMassForceOnARotatingBody) {
  // A cylinder along y at x = 3 m on a body spinning at 0.5 rad/s about z in
  // still water (no gravity, no drag): the added mass resists the centripetal
  // acceleration of its points, F = rho V Ca w^2 (3, 0, 0) (the axial part
  // has Ca_t = 0); with no angular acceleration nothing else acts.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0], "environment": { "water": { "depth": 100 } },
    "bodies": [ { "name": "b", "type": "rigid", "mass": 100, "inertia": [10, 10, 10], "position": [0, 0, -10],
                  "angular_velocity": [0, 0, 0.5] } ],
    "forces": [ { "name": "c", "type": "morison", "body": "b", "from": [3, -1, 0], "to": [3, 1, 0], "diameter": 0.5,
                  "cd_normal": 0, "ca_normal": 1, "segments": 4 } ] })");
  System sys(*m);
  const auto F = test::channel_value(sys, "c.force", 0, sys.initial_state());
  const double V = M_PI * 0.25 * 0.25 * 2;
  EXPECT_NEAR(F[0], kRho * V * 0.25 * 3, 1e-9);
  EXPECT_NEAR(F[1], 0, 1e-9);
  EXPECT_NEAR(F[2], 0, 1e-9);
}
