// Planar models (the scene's `planar` key, issue 17 part 2): every dynamic
// body held in the plane by exact constraints (engine/planar.hpp). Checked:
// a ball-jointed pendulum under gravity tilted out of the plane swings in
// the plane with the period of the in-plane gravity (the exact period of
// the physical pendulum, test_util's pendulum_period) in every solver; a
// planar double pendulum on ball joints follows the same model on hinges
// (the plane by explicit joints); the degrees of freedom; a planar line in
// statics; a body off the plane is an input error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "engine/redundant_rows.hpp"
#include "engine/system.hpp"
#include "test_util.hpp"

namespace offdyn {
namespace {


// The bob of test_util's pendulum (m = 1 kg, I = 0.01 kg m^2, L = 2 m) on
// a ball joint, released at 60 degrees in the x-z plane, under gravity with
// a component of 3 m/s^2 out of the plane.
std::string ball_pendulum(const std::string& solver, double t_end, bool planar) {
  return std::string(R"J({ "parameters": { "L": 2.0, "th": "=60*pi/180" },)J") + (planar ? R"J( "planar": [0, 1, 0],)J" : "") +
         R"J( "gravity": [0, -3, -9.81],
    "bodies": [ { "name": "bob", "type": "rigid", "mass": 1, "inertia": [0.01, 0.01, 0.01],
                  "position": ["=L*sin(th)", 0, "=-L*cos(th)"] } ],
    "joints": [ { "name": "pin", "type": "spherical", "body1": "ground", "body2": "bob", "at": [0, 0, 0] } ],
    "analysis": [ { "type": "dynamic", "t_end": )J" + std::to_string(t_end) + R"J(, "solver": )J" + solver + R"J( } ] })J";
}

const char* kSolvers[] = {R"({ "type": "rk4", "dt": 1e-3 })",
                          R"({ "type": "dopri5", "rtol": 1e-10, "atol": 1e-12 })",
                          R"({ "type": "idas", "rtol": 1e-9, "atol": 1e-11 })",
                          R"({ "type": "generalized_alpha", "dt": 5e-4 })"};

// After one period the bob is back where it started, and it never left
// the plane (|y| at round-off). Tolerances: the solvers' own errors over a
// period (rk4 dt^4, dopri5 and idas their tolerances, generalized_alpha
// second order: 1e-4 m at dt = 5e-4 s).
TEST(Planar, BallPendulumSwingsInThePlaneWithTheInPlanePeriod) {
  const double T = test::pendulum_period(60), L = 2;
  const Vec3 x0(L * std::sin(M_PI / 3), 0, -L * std::cos(M_PI / 3));
  const double tol[] = {1e-6, 1e-6, 1e-4, 1e-3};
  for (int s = 0; s < 4; ++s) {
    auto m = test::compile_ok(ball_pendulum(kSolvers[s], T, true));
    ASSERT_TRUE(m);
    const test::RunOutcome r = test::integrate(*m, T / 20);
    ASSERT_TRUE(r.result.ok) << kSolvers[s] << ": " << r.result.message;
    double y_max = 0;
    for (const auto& st : r.rec.y) y_max = std::max(y_max, std::abs(st[1]));
    EXPECT_LT(y_max, 1e-9) << kSolvers[s];
    const auto& end = r.rec.y.back();
    EXPECT_NEAR((Vec3(end[0], end[1], end[2]) - x0).norm(), 0, tol[s] * L) << kSolvers[s];
    std::printf("[planar] ball pendulum, %s: after one period %.3g m from the start, |y| at most %.3g m\n", kSolvers[s],
                (Vec3(end[0], end[1], end[2]) - x0).norm(), y_max);
  }
  // Without the plane the tilted gravity swings it out (the test can fail).
  auto free = test::compile_ok(ball_pendulum(kSolvers[0], 1.0, false));
  const test::RunOutcome f = test::integrate(*free, 0.5);
  EXPECT_GT(std::abs(f.rec.y.back()[1]), 0.1);
}

// A double pendulum (two rods 1 m, 2 kg and 1 kg) released at 40 and 20
// degrees: on ball joints under `planar`, against the same on hinges about
// y (the plane by explicit joints, no `planar`). The same trajectory to the
// solvers' error: 1e-6 m over 2 s (generalized_alpha 1e-4 m).
std::string double_pendulum(const std::string& solver, bool planar) {
  const std::string joint = planar ? R"J("type": "spherical")J" : R"J("type": "revolute", "axis": [0, 1, 0])J";
  return std::string(R"J({ "parameters": { "a": "=40*pi/180", "b": "=20*pi/180" },)J") + (planar ? R"J( "planar": [0, 1, 0],)J" : "") +
         R"J( "bodies": [
      { "name": "r1", "type": "rigid", "mass": 2, "inertia": [0.17, 0.17, 0.01], "position": ["=0.5*sin(a)", 0, "=-0.5*cos(a)"] },
      { "name": "r2", "type": "rigid", "mass": 1, "inertia": [0.085, 0.085, 0.005],
        "position": ["=sin(a) + 0.5*sin(b)", 0, "=-cos(a) - 0.5*cos(b)"] } ],
    "joints": [ { "name": "j1", "body1": "ground", "body2": "r1", "at": [0, 0, 0], )J" + joint + R"J( },
                { "name": "j2", "body1": "r1", "body2": "r2", "at": ["=sin(a)", 0, "=-cos(a)"], )J" + joint + R"J( } ],
    "analysis": [ { "type": "dynamic", "t_end": 2, "solver": )J" + solver + R"J( } ] })J";
}

TEST(Planar, DoublePendulumOnBallJointsFollowsTheHingedOne) {
  const double tol[] = {1e-6, 1e-6, 1e-4, 1e-4};
  for (int s = 0; s < 4; ++s) {
    auto mp = test::compile_ok(double_pendulum(kSolvers[s], true));
    auto mh = test::compile_ok(double_pendulum(kSolvers[s], false));
    ASSERT_TRUE(mp && mh);
    const test::RunOutcome p = test::integrate(*mp, 0.1), h = test::integrate(*mh, 0.1);
    ASSERT_TRUE(p.result.ok) << kSolvers[s] << ": " << p.result.message;
    ASSERT_TRUE(h.result.ok) << kSolvers[s] << ": " << h.result.message;
    ASSERT_EQ(p.rec.y.size(), h.rec.y.size());
    double worst = 0;
    for (std::size_t k = 0; k < p.rec.y.size(); ++k)
      for (int b = 0; b < 2; ++b)
        for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(p.rec.y[k][13 * b + i] - h.rec.y[k][13 * b + i]));
    EXPECT_LT(worst, tol[s]) << kSolvers[s];
    std::printf("[planar] double pendulum, %s: worst position difference %.3g m\n", kSolvers[s], worst);
    // It moved: the second rod swings by decimetres.
    EXPECT_GT(std::abs(p.rec.y.back()[13] - p.rec.y.front()[13]), 0.05);
  }
}

// Degrees of freedom: 12 velocity coordinates; on ball joints 6 rows of
// joints and 6 of the plane, 2 of them dependent (the joints' rows along
// y); on hinges 10 rows. Either way 2 freedoms, as a planar double pendulum has.
TEST(Planar, DegreesOfFreedomAreCounted) {
  for (bool planar : {true, false}) {
    auto m = test::compile_ok(double_pendulum(kSolvers[0], planar));
    System sys(*m);
    const std::vector<double> y = sys.initial_state();
    const FreedomCount c = count_freedoms(sys, 0, y.data());
    EXPECT_EQ(c.coordinates, 12);
    EXPECT_EQ(c.rows, planar ? 12 : 10);
    EXPECT_EQ(c.planar_rows, planar ? 6 : 0);
    EXPECT_EQ(c.dof(), 2) << planar;
    if (!planar) continue;
    // The rows taken out are the joints' along y (rows 1 and 4), never the
    // plane's: the plane must hold whichever joint a stage releases.
    const std::vector<char> dep = dependent_rows(sys, 0, y.data());
    EXPECT_EQ(dep, std::vector<char>({0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0}));
  }
}

// `offdyn run` reports the freedoms in summary.json.
TEST(Planar, SummaryGivesTheDegreesOfFreedom) {
  const std::string dir = testing::TempDir() + "/planar_cli";
  std::ofstream(dir + ".json") << double_pendulum(R"({ "type": "rk4", "dt": 1e-3 })", true);
  const test::CliRun r = test::run_offdyn_cli("run " + dir + ".json -q --t-end 0.1 --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s = test::read_text(dir + "/summary.json");
  for (const char* key : {"\"degrees_of_freedom\": 2", "\"planar_rows\": 6", "\"velocity_coordinates\": 12",
                          "\"independent_rows\": 10", "\"planar_normal\""})
    EXPECT_NE(s.find(key), std::string::npos) << key;
}

// A line slung between two ball joints under gravity tilted out of the plane
// (the reel model's pipe is planar): statics finds the in-plane catenary
// (every element at y = 0, nothing pulls it off), with the plane's rows
// that duplicate the end joint's taken out; a dynamic stage keeps it there.
TEST(Planar, LineInStaticsAndDynamicsStaysInThePlane) {
  for (const char* solver : {R"({ "type": "generalized_alpha", "dt": 0.01 })", R"({ "type": "rk4", "dt": 1e-4 })"}) {
    auto m = test::compile_ok(std::string(R"J({ "planar": [0, 1, 0], "gravity": [0, -4, -9.81],
      "assemblies": [ { "name": "pipe", "type": "line", "elements": 10, "from": [0, 0, 0], "to": [10, 0, 0], "length": 10.5,
          "buoyancy": false, "damping": { "ratio": 0.05 },
          "section": { "outer_diameter": 0.1143, "wall_thickness": 0.0079, "youngs_modulus": 2.07e11, "density": 7850 },
          "ends": { "first": { "joint": "spherical" }, "last": { "joint": "spherical" } } } ],
      "analysis": [ { "type": "static", "load_steps": 4 }, { "type": "dynamic", "t_end": 0.2, "solver": )J") + solver + " } ] }");
    ASSERT_TRUE(m);
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    double t = 0;
    ASSERT_EQ(test::run_stages(*m, sys, y, t), "") << solver;
    for (const auto& b : m->bodies)
      if (b.dynamic()) EXPECT_NEAR(y[b.state_offset + 1], 0, 1e-9) << b.name << " " << solver;
    // It sags in the plane (a catenary of 10.5 m over 10 m: ~1.4 m).
    const BodyDef& mid = m->bodies[m->body_index.at("pipe.5")];
    EXPECT_LT(y[mid.state_offset + 2], -1.0);
  }
}

// A body off the plane, or moving out of it, is an input error at its pointer.
TEST(Planar, BodiesOffThePlaneAreInputErrors) {
  const std::string off = test::compile_errors(R"J({ "planar": [0, 1, 0],
    "bodies": [ { "name": "a", "type": "point_mass", "mass": 1, "position": [1, 0, 0] },
                { "name": "b", "type": "point_mass", "mass": 1, "position": [1, 0.5, 0] },
                { "name": "c", "type": "rigid", "mass": 1, "inertia": [1, 1, 1], "angular_velocity": [1, 0, 0] },
                { "name": "d", "type": "point_mass", "mass": 1, "velocity": [0, 2, 0] } ] })J");
  EXPECT_EQ(off.find("/bodies/0"), std::string::npos) << off;
  EXPECT_NE(off.find("/bodies/1: body 'b' starts 0.5 m off the plane"), std::string::npos) << off;
  EXPECT_NE(off.find("/bodies/2: body 'c' starts turning about an axis in the plane"), std::string::npos) << off;
  EXPECT_NE(off.find("/bodies/3: body 'd' starts moving out of the plane"), std::string::npos) << off;
  const std::string zero = test::compile_errors(R"J({ "planar": [0, 0, 0] })J");
  EXPECT_NE(zero.find("/planar"), std::string::npos) << zero;
}

}  // namespace
}  // namespace offdyn
