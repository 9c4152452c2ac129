// `roller` (elements/roller.cpp) against statics and closed forms: a pipe
// pinned at one end on one roller (rigid-body equilibrium: the roller's
// share of the weight); a pipe on a pin and two rollers (the continuous beam
// on three supports, converging with N); a roller pushed into a pinned span
// and moved along it (the point-load deflection of a simply supported beam,
// and no jump in force where the contact passes from element to element);
// a pipe dragged over a roller (friction mu N against the sliding, and the
// pins taking it); a roller clear of the pipe (no force); bad entries.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A 10 m pipe (direct properties, no shear deformation: GA = EA) along x
// at height 1 m, dry; rollers of radius 0.1 m, so the axes are
// kReach = 0.1 + 0.05715 apart at contact.
constexpr double kL = 10, kW = 16 * 9.81, kEI = 6.3e5, kReach = 0.1 + 0.05715, kZ = 1;
const char* kSection = R"("section": { "mass_per_length": 16, "diameter": 0.1143, "EA": 1e9, "EI": 6.3e5, "GJ": 5e5 },
      "buoyancy": false)";

std::string roller(const std::string& name, double x, double z, double k, const std::string& extra = "") {
  return R"({ "name": ")" + name + R"(", "type": "roller", "body": "ground", "point": [)" + num(x) + ", 0, " + num(z) +
         R"(], "axis": [0, 1, 0], "radius": 0.1, "line": "pipe", "stiffness": )" + num(k) + extra + " }";
}

std::string pipe(int N, const std::string& ends, const std::string& extra = "") {
  return R"({ "name": "pipe", "type": "line", "elements": )" + std::to_string(N) + R"(, "from": [0, 0, 1], "to": [10, 0, 1],
      )" + kSection + R"(, "ends": )" + ends + extra + " }";
}

struct Statics {
  std::unique_ptr<Model> m;
  std::unique_ptr<System> sys;
  std::vector<double> y;
  bool ok = false;
  std::vector<double> ch(const std::string& c) { return test::channel_value(*sys, c, 0, y); }
};

Statics statics(const std::string& scene) {
  Statics s;
  s.m = test::compile_ok(scene);
  if (!s.m) return s;
  s.sys = std::make_unique<System>(*s.m);
  s.y = s.sys->initial_state();
  double t = 0;
  const std::string failure = test::run_stages(*s.m, *s.sys, s.y, t);
  EXPECT_EQ(failure, "");
  s.ok = failure.empty();
  return s;
}

}  // namespace

TEST(Roller, PinnedPipeOnOneRollerCarriesItsShareOfTheWeight) {
  // Pinned at x = 0, resting on a roller at x = a: moments about the pin
  // give R = w L^2 / (2 a), the pin the rest. The line's element weights sit
  // at the element centres, whose moment about the pin is exactly w L^2 / 2.
  // Tolerance 5e-4 of R: the pipe's slope at the roller (theta ~ w a^3/(24 EI)
  // ~ 4e-3) tilts the contact normal by theta (cos: 1e-5) and moves the
  // loaded point along the pipe by reach * theta ~ 0.6 mm (1e-4 of a).
  const double a = 7.25;
  Statics s = statics(R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ )" + pipe(20, R"({ "first": { "joint": "spherical" } })") + R"( ],
    "forces": [ )" + roller("R1", a, kZ - kReach, 1e8) + R"( ],
    "analysis": [ { "type": "static" } ] })");
  ASSERT_TRUE(s.m);
  const double R = kW * kL * kL / (2 * a);
  const std::vector<double> F = s.ch("R1.force"), pin = s.ch("pipe.end_first.reaction");
  std::printf("roller %.4f N (closed form %.4f), pin %.4f N, penetration %.3e m\n", F[2], R, pin[2],
              s.ch("R1.penetration")[0]);
  EXPECT_NEAR(F[2], R, 5e-4 * R);
  EXPECT_NEAR(s.ch("R1.normal_force")[0], R, 5e-4 * R);
  EXPECT_EQ(s.ch("R1.contact")[0], 1);
  // Equilibrium of the whole pipe to the static tolerance (1e-6 of the weight).
  EXPECT_NEAR(F[2] + pin[2], kW * kL, 1e-5 * kW * kL);
  EXPECT_NEAR(F[0] + pin[0], 0, 1e-5 * kW * kL);
  // The penetration is N / k.
  EXPECT_NEAR(s.ch("R1.penetration")[0], s.ch("R1.normal_force")[0] / 1e8, 1e-12);
}

TEST(Roller, PipeOnAPinAndTwoRollersConvergesToTheContinuousBeam) {
  // Two equal spans s = 5 m under the weight w: a pin at x = 0, rollers at
  // x = s and 2 s (the pipe's end). The continuous beam on three rigid
  // supports has end reactions 3 w s / 8 and 10 w s / 8 in the middle. The
  // rollers' compliance (k = 1e9) settles the middle 7 w s / (8 k) more
  // than the ends, which takes 6 EI / s^3 times that off the middle: 3e-6
  // of it. The rigid finite elements converge to the beam as 1/N^2.
  const double sp = 5;
  double err_prev = 0;
  for (int N : {10, 20, 40}) {
    Statics s = statics(R"({ "gravity": [0, 0, -9.81],
      "assemblies": [ )" + pipe(N, R"({ "first": { "joint": "spherical" } })") + R"( ],
      "forces": [ )" + roller("mid", sp, kZ - kReach, 1e9) + ", " + roller("end", 2 * sp, kZ - kReach, 1e9) + R"( ],
      "analysis": [ { "type": "static" } ] })");
    ASSERT_TRUE(s.m);
    const double mid = s.ch("mid.force")[2], end = s.ch("end.force")[2], pin = s.ch("pipe.end_first.reaction")[2];
    const double err = std::abs(mid / (10 * kW * sp / 8) - 1);
    std::printf("N = %d: middle %.4f N (beam %.4f), end %.4f, pin %.4f (beam %.4f), error %.3e\n", N, mid,
                10 * kW * sp / 8, end, pin, 3 * kW * sp / 8, err);
    EXPECT_NEAR(mid + end + pin, kW * kL, 1e-5 * kW * kL);
    EXPECT_NEAR(end, pin, 1e-3 * end);  // symmetric (to the slope effects of the first test)
    if (err_prev > 0) {
      EXPECT_GT(err_prev / err, 3.0) << "error does not fall as 1/N^2";  // 4 for 1/N^2
    }
    EXPECT_LT(err, 1.6 / (N * N));  // measured 1.18, 1.21, 1.28 / N^2 (see printout)
    err_prev = err;
  }
}

TEST(Roller, ContactMovesAlongThePipeWithoutJumps) {
  // A span pinned at both ends; a roller raised delta0 = 0.1 mm into it at
  // x = a, no gravity. A point load P at a on a simply supported beam
  // deflects it there by P a^2 b^2 / (3 EI L) (b = L - a), and the roller
  // spring takes P / k: P = delta0 / (a^2 b^2 / (3 EI L) + 1 / k). The roller
  // is moved along in 2 cm steps over four elements (N = 20: 0.5 m each),
  // so the contact passes three element joints. Measured: the force follows
  // the closed form to the discretisation's error, which falls as 1/N^2
  // (the ratio of the errors at N = 20 and 40); the step-to-step change of
  // the force departs from the closed form's by far less than the force's
  // own change over a step where it crosses a joint (no jump). The pins
  // hold the ends 10 m apart, so the bowed span stretches: a tension
  // ~ EA 2 delta0^2 / L^2 = 0.2 N, whose effect on P is ~1e-6 of it
  // (it grows as delta0^2: at 1 cm it would be 1e-2).
  const double k = 1e7, d0 = 1e-4;
  double worst[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    const int N = pass == 0 ? 20 : 40;
    double prev_err = NAN, worst_step = 0;
    for (int i = 0; i <= 100; ++i) {
      const double a = 3.0 + 0.02 * i, b = kL - a;
      Statics s = statics(R"({ "gravity": [0, 0, 0],
        "assemblies": [ )" + pipe(N, R"({ "first": { "joint": "spherical" }, "last": { "joint": "spherical" } })") + R"( ],
        "forces": [ )" + roller("R", a, kZ - kReach + d0, k) + R"( ],
        "analysis": [ { "type": "static" } ] })");
      ASSERT_TRUE(s.m);
      const double P = d0 / (a * a * b * b / (3 * kEI * kL) + 1 / k);
      const double F = s.ch("R.normal_force")[0];
      const double err = F / P - 1;
      worst[pass] = std::max(worst[pass], std::abs(err));
      if (i > 0) worst_step = std::max(worst_step, std::abs(err - prev_err));
      prev_err = err;
    }
    std::printf("N = %d: largest |F/P - 1| %.3e, largest change of F/P - 1 from one step to the next %.3e\n", N,
                worst[pass], worst_step);
    // No jump: the error varies with the roller's place within an element
    // (period l = L/N), smoothly: by at most 2 pi A da / l per step da for
    // a variation of amplitude A <= the largest error (measured: 0.46 and
    // 0.42 of that for N = 20, 40). A jump where the contact passes a joint
    // would be a step of the error's own size, some 4 (8) times the bound.
    const double l = kL / N, bound = 2 * M_PI * worst[pass] * 0.02 / l;
    EXPECT_LT(worst_step, bound);
  }
  EXPECT_LT(worst[0], 0.02);
  EXPECT_GT(worst[0] / worst[1], 3.0);  // 1/N^2: 4
}

TEST(Roller, PipeDraggedOverARollerFeelsMuTimesTheNormalForce) {
  // Both ends pinned to a carriage that moves at V = 0.5 m/s along x (ramped
  // in over 1 s); the roller, fixed, is raised 1 cm into the span (the
  // static stage finds the pipe's equilibrium on it first). The pipe
  // slides over it at V: friction mu N tanh(V / v_eps) = mu N against the
  // sliding (-x), along the pipe's axis; the contact moves 2.15 m along the
  // pipe (four elements) meanwhile. The pins take the friction: after the
  // ramp the pipe does not accelerate, so the pins' reactions along x add
  // up to mu N (to the pipe's vibration, damped by its SDEs).
  const double mu = 0.3;
  auto m = test::compile_ok(R"({ "gravity": [0, 0, 0],
    "motions": { "drag": { "type": "harmonic", "ramp": 1, "velocity": [0.5, 0, 0] } },
    "bodies": [ { "name": "cart", "type": "kinematic", "motion": "drag" } ],
    "assemblies": [ )" + pipe(20, R"({ "first": { "joint": "spherical", "body": "cart" },
                                       "last": { "joint": "spherical", "body": "cart" } })",
                             R"(, "damping": { "ratio": 0.2 })") + R"( ],
    "forces": [ )" + roller("R", 4, kZ - kReach + 0.01, 1e6, R"(, "damping": 1e3, "friction": 0.3)") + R"( ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 4.8,
                    "solver": { "type": "generalized_alpha", "adaptive": true, "rtol": 1e-4, "atol": 1e-8 } } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  ASSERT_EQ(test::run_stages(*m, sys, y, t), "");
  const std::vector<double> F = test::channel_value(sys, "R.force", t, y);
  const double N = test::channel_value(sys, "R.normal_force", t, y)[0];
  const double first = test::channel_value(sys, "pipe.end_first.reaction", t, y)[0];
  const double last = test::channel_value(sys, "pipe.end_last.reaction", t, y)[0];
  const double seg = test::channel_value(sys, "R.segment", t, y)[0];
  const double moved = test::channel_value(sys, "cart.position", t, y)[0];
  std::printf("t = %.2f: N %.3f N, friction (x) %.4f N = %.6f N mu, pins %.4f N, segment %.0f, moved %.4f m\n", t, N,
              F[0], -F[0] / N, first + last, seg, moved);
  EXPECT_GT(N, 100);
  // Along the axis of the element in contact (pitch p: axis (cos p, 0,
  // -sin p)) the force is the friction -mu N tanh(V / v_eps) = -mu N
  // (V / v_eps = 500); across it the normal force. 1e-3 covers the pipe's vibration
  // (the pipe's axis there turns by its slope rate times the output time).
  const double p = test::channel_value(sys, "pipe." + std::to_string(int(seg)) + ".euler_zyx", t, y)[1];
  const Vec3 axis(std::cos(p), 0, -std::sin(p)), Fv(F.data());
  std::printf("along the element: %.4f N = %.6f mu N; across %.4f N\n", Fv.dot(axis), -Fv.dot(axis) / (mu * N),
              (Fv - Fv.dot(axis) * axis).norm());
  EXPECT_NEAR(Fv.dot(axis), -mu * N, 1e-3 * mu * N);
  EXPECT_NEAR((Fv - Fv.dot(axis) * axis).norm(), N, 1e-3 * N);
  EXPECT_NEAR(first + last, -F[0], 0.02 * mu * N);  // pipe's inertia and vibration
  // The element under the roller: the one at 4 m - moved along the pipe.
  EXPECT_GT(moved, 1.5);
  EXPECT_EQ(seg, std::floor((4 - moved) / 0.5));
}

TEST(Roller, RollerClearOfThePipeGivesNoForce) {
  // 5 cm below the pipe: no force, contact 0, penetration -5 cm exactly.
  test::Probe p(R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ )" + pipe(10, R"({ "first": { "joint": "spherical" }, "last": { "joint": "spherical" } })") + R"( ],
    "forces": [ )" + roller("R", 4.3, kZ - kReach - 0.05, 1e8, R"(, "damping": 1e4, "friction": 0.5)") + " ] }");
  p.eval();
  EXPECT_EQ(p.ch("R.contact")[0], 0);
  EXPECT_EQ(Vec3(p.ch("R.force").data()).norm(), 0.0);
  EXPECT_NEAR(p.ch("R.penetration")[0], -0.05, 1e-12);
  EXPECT_EQ(p.ch("R.segment")[0], 4);
}

TEST(Roller, BadEntriesAreRejected) {
  const std::string head = R"({ "bodies": [ { "name": "box", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] } ],
    "assemblies": [ )" + pipe(4, "{}") + R"( ],
    "forces": [ { "name": "spring", "type": "spring_damper", "from": "box", "to": "ground", "stiffness": 1 }, )";
  auto errors = [&](const std::string& r) { return test::compile_errors(head + r + " ] }"); };
  const std::string ok = R"("type": "roller", "body": "box", "radius": 0.1, "stiffness": 1e6)";
  std::string e = errors(R"({ "name": "r", )" + ok + R"(, "line": "spring" })");
  EXPECT_NE(e.find("/forces/1/line"), std::string::npos) << e;
  EXPECT_NE(e.find("'spring' is a 'spring_damper'"), std::string::npos) << e;
  e = errors(R"({ "name": "r", )" + ok + R"(, "line": "box" })");
  EXPECT_NE(e.find("no line or beam named 'box'"), std::string::npos) << e;
  e = errors(R"({ "name": "r", "type": "roller", "body": "pipe.2", "radius": 0.1, "stiffness": 1e6, "line": "pipe" })");
  EXPECT_NE(e.find("/forces/1/body"), std::string::npos) << e;
  EXPECT_NE(e.find("fixed to a body of the line it supports"), std::string::npos) << e;
  e = errors(R"({ "name": "r", )" + ok + R"(, "line": "pipe", "axis": [0, 0, 0] })");
  EXPECT_NE(e.find("/forces/1/axis"), std::string::npos) << e;
  e = errors(R"({ "name": "r", "type": "roller", "body": "box", "stiffness": -1, "line": "pipe" })");
  EXPECT_NE(e.find("/forces/1/stiffness"), std::string::npos) << e;
  EXPECT_NE(e.find("radius"), std::string::npos) << e;
  // The program: exit 2 with the pointer, line and column.
  const std::string path = testing::TempDir() + "roller_bad.json";
  std::ofstream(path) << head + R"({ "name": "r", )" + ok + R"(, "line": "spring" } ] })";
  const test::CliRun run = test::run_offdyn_cli("validate " + path);
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_NE(run.err.find("/forces/1/line"), std::string::npos) << run.err;
}

TEST(Roller, TwoInclinedRollersMakeAVRoller) {
  // A V-roller as two rollers whose axes are inclined at +-45 degrees
  // across the pipe, under the pipe of the first test: the normals lie in
  // the plane across the pipe, 45 degrees off vertical, so each roller
  // takes N = R / (2 cos 45) of the support force R = w L^2 / (2 a), their
  // lateral parts cancel, and the V holds the pipe on its centre line.
  // Tolerance as in the first test (the pipe's slope at the support).
  const double a = 7.25, c45 = std::sqrt(0.5), r = kReach;
  auto vroll = [&](const std::string& name, double side) {
    return R"({ "name": ")" + name + R"(", "type": "roller", "body": "ground", "point": [)" + num(a) + ", " +
           num(side * c45 * r) + ", " + num(kZ - c45 * r) + R"(], "axis": [0, )" + num(c45) + ", " + num(side * c45) +
           R"(], "radius": 0.1, "line": "pipe", "stiffness": 1e8 })";
  };
  Statics s = statics(R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ )" + pipe(20, R"({ "first": { "joint": "spherical" } })") + R"( ],
    "forces": [ )" + vroll("V1", 1) + ", " + vroll("V2", -1) + R"( ],
    "analysis": [ { "type": "static" } ] })");
  ASSERT_TRUE(s.m);
  const double R = kW * kL * kL / (2 * a);
  const std::vector<double> F1 = s.ch("V1.force"), F2 = s.ch("V2.force");
  std::printf("V: normal forces %.4f, %.4f N (R / sqrt 2 = %.4f), lateral %.3e N, pipe.14 at y = %.3e m\n",
              s.ch("V1.normal_force")[0], s.ch("V2.normal_force")[0], R * c45, F1[1] + F2[1], s.ch("pipe.14.position")[1]);
  EXPECT_NEAR(s.ch("V1.normal_force")[0], R * c45, 5e-4 * R);
  EXPECT_NEAR(s.ch("V2.normal_force")[0], R * c45, 5e-4 * R);
  EXPECT_NEAR(F1[2] + F2[2], R, 5e-4 * R);
  EXPECT_NEAR(F1[1], -F2[1], 1e-6 * R);
  EXPECT_NEAR(F1[1], -R / 2, 5e-4 * R);  // V1 on the +y side pushes towards -y
  EXPECT_NEAR(s.ch("pipe.14.position")[1], 0, 1e-9);
}

TEST(Roller, PaidOutPipeRunsOverTheRoller) {
  // The pay-out scene of tests/test_staging.cpp (10 m of line hanging from
  // a guide at S, 5 elements of 2 m out and 5 stored, paid out downwards at
  // 0.5 m/s: one element leaves the guide every 4 s), with a roller 3 m
  // below S pressing 1 cm into the pipe from the side. The elements run
  // over the roller as they are paid out: the segment under it advances by
  // one for each element released, and the roller presses most of the
  // time (each release starts an axial wave and a swing of the hanging
  // line that lifts it clear of the roller for a while).
  // The force is not smooth: the 2 m rigid elements of a nearly flexible
  // line (EI 100 N m^2) kink at their joints, and each joint passing the
  // roller changes how far the line is pushed aside.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -10],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 5, "from": [0, 0, -10], "to": [0, 0, 0],
      "section": { "mass_per_length": 10, "diameter": 0.05, "EA": 1e6, "EI": 100 },
      "damping": { "ratio": 0.5 }, "buoyancy": false, "payout": { "stored": 5, "speed": 0.5 } } ],
    "forces": [ { "name": "R", "type": "roller", "body": "ground", "at": [0.165, 0, -3], "axis": [0, 1, 0],
                  "radius": 0.15, "line": "pipe", "stiffness": 1e5, "damping": 100 } ],
    "analysis": [ { "type": "static" }, { "type": "dynamic", "t_end": 16,
                    "solver": { "type": "generalized_alpha", "dt": 2e-3 } } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  ASSERT_TRUE(test::solve_static(*m, sys, y).ok);
  const double seg0 = test::channel_value(sys, "R.segment", 0, y)[0];
  EXPECT_EQ(test::channel_value(sys, "R.contact", 0, y)[0], 1);
  test::Recorder rec;
  rec.n = sys.size();
  SolverStats stats;
  double t = 0;
  ASSERT_TRUE(m->stages[1].solver->integrate(sys, y, t, 16, 0.05, rec, stats).ok);
  int pressing = 0;
  for (std::size_t i = 0; i < rec.t.size(); ++i) pressing += test::channel_value(sys, "R.contact", rec.t[i], rec.y[i])[0] > 0;
  const double te = rec.t.back();
  const double seg1 = test::channel_value(sys, "R.segment", te, rec.y.back())[0];
  const double out0 = 5, out1 = test::channel_value(sys, "pipe.elements_out", te, rec.y.back())[0];
  std::printf("segment %.0f -> %.0f, elements out 5 -> %.0f, pressing at %d of %zu samples\n", seg0, seg1, out1, pressing,
              rec.t.size());
  EXPECT_EQ(out1 - out0, 4);
  EXPECT_EQ(seg1 - seg0, out1 - out0);
  EXPECT_GT(pressing, 0.6 * rec.t.size());  // measured 73 %: the line swings clear for a while after each release
}
