// Time functions: values against closed forms, rates and accelerations
// against central differences of the values (h = 1e-4: truncation error
// ~h^2 f''' / 6 ~ 1e-9 for these smooth signals, so 1e-6 is safe).
#include <cmath>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {
const Motion& motion(const Model& m, const std::string& name) { return *m.motion_by_name.at(name); }
}  // namespace

TEST(HarmonicMotion, SeedEquation93WithDerivatives) {
  auto m = test::compile_ok(R"({ "motions": { "deck": { "type": "harmonic",
      "heave": [ { "amplitude": 0.1343, "period": 8.0 }, { "amplitude": 0.05, "omega": 2.0, "phase_deg": 30 } ],
      "roll":  [ { "amplitude": 0.0045, "omega": 0.785, "phase_deg": 90 } ],
      "pitch": [ { "amplitude": 0.02, "omega": 0.5 } ],
      "yaw":   [ { "amplitude": 0.1, "omega": 0.3, "phase": 0.2 } ] } } })");
  ASSERT_TRUE(m);
  const Motion& d = motion(*m, "deck");
  ASSERT_TRUE(d.is_pose());
  const double t = 3.7;
  const PoseSample p = d.pose(t);
  const double heave = 0.1343 * std::sin(2 * M_PI / 8 * t) + 0.05 * std::sin(2 * t + M_PI / 6);
  EXPECT_NEAR(p.offset.z(), heave, 1e-14);
  const double roll = 0.0045 * std::sin(0.785 * t + M_PI / 2), pitch = 0.02 * std::sin(0.5 * t),
               yaw = 0.1 * std::sin(0.3 * t + 0.2);
  EXPECT_NEAR((p.rotation - euler_zyx_to_matrix(yaw, pitch, roll)).norm(), 0, 1e-14);
  // Velocity, acceleration, angular velocity and angular acceleration by differences.
  const double h = 1e-4;
  const PoseSample a = d.pose(t - h), b = d.pose(t + h);
  EXPECT_NEAR((p.velocity - (b.offset - a.offset) / (2 * h)).norm(), 0, 1e-8);
  EXPECT_NEAR((p.acceleration - (b.velocity - a.velocity) / (2 * h)).norm(), 0, 1e-8);
  const Mat3 Rdot = (b.rotation - a.rotation) / (2 * h);
  const Mat3 W = Rdot * p.rotation.transpose();  // skew(omega) in world axes
  EXPECT_NEAR((p.omega - Vec3(W(2, 1), W(0, 2), W(1, 0))).norm(), 0, 1e-8);
  EXPECT_NEAR((p.alpha - (b.omega - a.omega) / (2 * h)).norm(), 0, 1e-8);
}

TEST(HarmonicMotion, RampFadesInSmoothly) {
  auto m = test::compile_ok(R"({ "motions": { "d": { "type": "harmonic", "ramp": 10,
      "surge": [ { "amplitude": 2, "period": 5, "phase_deg": 90 } ] } } })");
  const Motion& d = motion(*m, "d");
  EXPECT_EQ(d.pose(0).offset.x(), 0);
  EXPECT_EQ(d.pose(0).velocity.x(), 0);
  EXPECT_NEAR(d.pose(12.5).offset.x(), 2 * std::sin(2 * M_PI / 5 * 12.5 + M_PI / 2), 1e-14);
  const double t = 4.2, h = 1e-4;
  EXPECT_NEAR(d.pose(t).velocity.x(), (d.pose(t + h).offset.x() - d.pose(t - h).offset.x()) / (2 * h), 1e-7);
  EXPECT_NEAR(d.pose(t).acceleration.x(), (d.pose(t + h).velocity.x() - d.pose(t - h).velocity.x()) / (2 * h), 1e-7);
}

TEST(HarmonicMotion, SteadyVelocityIsAddedWithoutTheRamp) {
  auto m = test::compile_ok(R"({ "motions": { "d": { "type": "harmonic", "ramp": 10, "velocity": [0.2, -0.1, 0],
      "heave": [ { "amplitude": 1, "period": 8 } ] } } })");
  const Motion& d = motion(*m, "d");
  EXPECT_NEAR((d.pose(3).offset - Vec3(0.6, -0.3, d.pose(3).offset.z())).norm(), 0, 1e-15);
  EXPECT_NEAR((d.pose(0).velocity - Vec3(0.2, -0.1, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(d.pose(12).offset.z(), std::sin(2 * M_PI / 8 * 12), 1e-14);
  EXPECT_EQ(d.pose(5).acceleration.x(), 0.0);
}

TEST(ExprMotion, ValueAndNumericalDerivatives) {
  auto m = test::compile_ok(R"({ "parameters": { "w": 1.3 },
      "motions": { "f": { "type": "expr", "value": "=2*sin(w*t) + t^2" } } })");
  const ScalarSample s = motion(*m, "f").scalar(0.8);
  EXPECT_NEAR(s.value, 2 * std::sin(1.04) + 0.64, 1e-14);
  EXPECT_NEAR(s.rate, 2 * 1.3 * std::cos(1.04) + 1.6, 1e-7);
  EXPECT_NEAR(s.accel, -2 * 1.69 * std::sin(1.04) + 2, 1e-5);  // second difference: roundoff eps/h^2 ~ 2e-8 * |f|
}

TEST(TableMotion, LinearAndCubicInterpolation) {
  auto m = test::compile_ok(R"({ "motions": {
      "lin": { "type": "table", "points": [[0, 0], [1, 2], [3, 0]] },
      "cub": { "type": "table", "interpolation": "cubic", "points": [[0, 0], [1, 1], [2, 8], [3, 27], [4, 64]] },
      "hat": { "type": "table", "interpolation": "cubic", "points": [[0, 0], [1, 1], [2, 0]] },
      "csv": { "type": "table", "file": "tests/data/payout.csv" } } })");
  ASSERT_TRUE(m);
  const Motion& lin = motion(*m, "lin");
  EXPECT_NEAR(lin.scalar(0.5).value, 1, 1e-15);
  EXPECT_NEAR(lin.scalar(2).value, 1, 1e-15);
  EXPECT_NEAR(lin.scalar(2).rate, -1, 1e-15);
  EXPECT_EQ(lin.scalar(-1).value, 0);
  EXPECT_EQ(lin.scalar(9).value, 0);  // held outside the table
  // Natural spline through (0,0), (1,1), (2,0): M1 = -3 from M0 + 4 M1 + M2 = -12,
  // so f(0.5) = 0.5 + 3 * 0.375 / 6 = 0.6875, f'(1) = 0, f''(1) = -3.
  const Motion& hat = motion(*m, "hat");
  EXPECT_NEAR(hat.scalar(0.5).value, 0.6875, 1e-14);
  EXPECT_NEAR(hat.scalar(1.0).rate, 0, 1e-14);
  EXPECT_NEAR(hat.scalar(1.0).accel, -3, 1e-14);
  const Motion& cub = motion(*m, "cub");
  EXPECT_NEAR(cub.scalar(2).value, 8, 1e-12);  // exact at the knots
  const double h = 1e-5;
  EXPECT_NEAR(cub.scalar(2.3).rate, (cub.scalar(2.3 + h).value - cub.scalar(2.3 - h).value) / (2 * h), 1e-6);
  const Motion& csv = motion(*m, "csv");
  EXPECT_NEAR(csv.scalar(1.5).value, -0.75, 1e-12);
}

TEST(TableMotion, BadTables) {
  const std::string e = test::compile_errors(R"({ "motions": {
      "a": { "type": "table", "points": [[0, 0], [0, 1]] },
      "b": { "type": "table", "points": [[0, 0]] },
      "c": { "type": "table", "file": "no/such.csv" },
      "d": { "type": "table", "points": [[0, 0], [1, 1]], "file": "x.csv" } } })");
  EXPECT_NE(e.find("/motions/a: table times must increase"), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/b: a table needs at least 2 rows"), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/c/file: cannot open table file"), std::string::npos) << e;
  EXPECT_NE(e.find("/motions/d: give exactly one of 'file' and 'points'"), std::string::npos) << e;
}
