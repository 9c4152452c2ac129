// Forces of every element type against values worked out by hand, plus
// action = reaction and moment balance, which every element must satisfy.
#include <cmath>

#include "elements/absorber_characteristic.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

using test::Probe;

std::string two_points(const std::string& force, const std::string& pos_b = "[0, 0, -3]") {
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 2, "inertia": [1, 1, 1], "position": [0, 0, 0] },
                { "name": "b", "type": "point_mass", "mass": 1, "position": )" + pos_b + R"( } ],
    "forces": [ )" + force + " ] }";
}

}  // namespace

TEST(SpringDamper, TwoWayWithDamping) {
  Probe p(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                          "stiffness": 1000, "damping": 10, "free_length": 2 })"));
  p.set_velocity("b", {0, 0, -0.5});  // lengthening at 0.5 m/s
  // tension = k (3 - 2) + c 0.5 = 1005 N, pulling b up towards a.
  EXPECT_NEAR(p.ch("s.tension")[0], 1005, 1e-9);
  EXPECT_NEAR(p.ch("s.force")[2], 1005, 1e-9);
  EXPECT_NEAR(p.load("a").force.z(), -1005, 1e-9);
  EXPECT_NEAR(p.ch("s.extension")[0], 1, 1e-12);
}

TEST(SpringDamper, CompressedSpringPushesApart) {
  Probe p(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                          "stiffness": 1000, "free_length": 4 })"));
  EXPECT_NEAR(p.ch("s.tension")[0], -1000, 1e-9);
  EXPECT_NEAR(p.load("b").force.z(), -1000, 1e-9);  // b pushed further down
}

TEST(SpringDamper, TensionOnlyAndCompressionOnly) {
  Probe t(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                          "stiffness": 1000, "free_length": 4, "acts": "tension" })"));
  EXPECT_EQ(t.ch("s.tension")[0], 0);
  Probe c(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                          "stiffness": 1000, "free_length": 2, "acts": "compression" })"));
  EXPECT_EQ(c.ch("s.tension")[0], 0);
  Probe c2(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                           "stiffness": 1000, "free_length": 4, "acts": "compression" })"));
  EXPECT_NEAR(c2.ch("s.tension")[0], -1000, 1e-9);
}

TEST(SpringDamper, GapIsADeadBand) {
  Probe in(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                           "stiffness": 1000, "damping": 50, "free_length": 2.5, "gap": 0.6 })"));
  in.set_velocity("b", {0, 0, -1});
  EXPECT_EQ(in.ch("s.tension")[0], 0);  // |3 - 2.5| < 0.6: free play, no damping either
  Probe out(two_points(R"({ "name": "s", "type": "spring_damper", "from": "a", "to": "b",
                            "stiffness": 1000, "free_length": 2, "gap": 0.25 })"));
  EXPECT_NEAR(out.ch("s.tension")[0], 750, 1e-9);  // k (1 - 0.25)
}

TEST(Rope, OverASheaveWithPartsAndPayout) {
  // Winch at (0,0,0), sheave at (4,0,3) on ground, load at (4,0,-2) hanging on 2 falls.
  Probe p(R"({ "gravity": [0, 0, 0],
    "motions": { "pay": { "type": "expr", "value": "0.5*t", "rate": "0.5" } },
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 1, "position": [4, 0, -2] } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[0, 0, 0], [4, 0, 3], "load"],
                  "parts": [1, 2], "EA": 1e6, "length": 14, "damping": 100, "payout": "pay" } ] })");
  // l = 5 + 2*5 = 15, L(0) = 14: T = EA (15 - 14)/14 + c (0 - 0.5)
  const double T = 1e6 / 14 - 50;
  EXPECT_NEAR(p.ch("r.tension")[0], T, 1e-6);
  EXPECT_NEAR(p.ch("r.length")[0], 15, 1e-12);
  EXPECT_NEAR(p.ch("r.stiffness")[0], 1e6 / 14, 1e-6);
  EXPECT_NEAR(p.load("load").force.z(), 2 * T, 1e-6);  // two falls lift the load
  // At t = 2 s the payout is 1 m: L = 15, the rope is just slack.
  EXPECT_NEAR(p.ch("r.unstretched_length", 2.0)[0], 15, 1e-9);
  EXPECT_EQ(p.ch("r.tension", 2.01)[0], 0);
}

// The run-time side of the rope (issue 22): its stiffness for the
// step-stability watch follows L(t) = length + payout(t), parts^2 EA/L per
// segment, and it faults at its floor min_length (default length / 1000),
// naming itself and the time.
TEST(Rope, StiffnessFollowsTheHaulInAndTheFloorStopsTheRun) {
  Probe p(R"({ "gravity": [0, 0, 0],
    "motions": { "haul": { "type": "expr", "value": "-0.5*t", "rate": "-0.5" } },
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 1, "position": [4, 0, -2] } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[0, 0, 0], [4, 0, 3], "load"],
                  "parts": [1, 2], "EA": 1e6, "length": 14, "payout": "haul" } ] })");
  ASSERT_TRUE(p.model);
  const ForceElement& rope = *p.model->forces[0];
  const EvalContext at(10, p.sys->workspace().kin.data());  // L = 14 - 5 = 9 m
  const auto k = rope.stiffness_at(at);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_DOUBLE_EQ(k[0].k, 1e6 / 9);
  EXPECT_DOUBLE_EQ(k[1].k, 4 * 1e6 / 9);  // two falls: parts^2
  EXPECT_DOUBLE_EQ(rope.stiffness()[0].k, 1e6 / 14);  // the start-up advice: L = length
  EXPECT_EQ(rope.fault(at), "");
  // The floor 0.014 m is reached at t = (14 - 0.014) / 0.5 = 27.972 s.
  EXPECT_EQ(rope.fault(EvalContext(27.97, p.sys->workspace().kin.data())), "");
  const std::string f = rope.fault(EvalContext(27.98, p.sys->workspace().kin.data()));
  EXPECT_NE(f.find("rope 'r' hauled in to its floor at t = 27.98 s"), std::string::npos) << f;
  EXPECT_NE(f.find("min_length = 0.014 m"), std::string::npos) << f;
  // Past L = 0 the watch is given the floor's stiffness, never a negative or infinite one.
  EXPECT_DOUBLE_EQ(rope.stiffness_at(EvalContext(40, p.sys->workspace().kin.data()))[0].k, 1e6 / 0.014);
  const std::string e = test::compile_errors(R"({ "bodies": [ { "name": "load", "type": "point_mass", "mass": 1 } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[0, 0, 1], "load"], "EA": 1e6, "length": 2,
                  "min_length": 2 } ] })");
  EXPECT_NE(e.find("/forces/0/min_length"), std::string::npos) << e;
  EXPECT_NE(e.find("the floor must lie below the rope's length"), std::string::npos) << e;
}

TEST(Rope, NeverPushes) {
  Probe p(two_points(R"({ "name": "r", "type": "rope", "path": ["a", "b"], "EA": 1e6, "length": 3.01 })"));
  EXPECT_EQ(p.ch("r.tension")[0], 0);
  Probe q(two_points(R"({ "name": "r", "type": "rope", "path": ["a", "b"], "EA": 1e6, "length": 2.99, "damping": 1e9 })"));
  q.set_velocity("b", {0, 0, 1});  // closing fast: damping would push; the rope goes slack instead
  EXPECT_EQ(q.ch("r.tension")[0], 0);
}

TEST(Clearance, FreeInsideGapAndUnilateralOutside) {
  const auto scene = [](const char* pos, const char* side) {
    return two_points(std::string(R"({ "name": "g", "type": "clearance", "from": "a", "to": "b",
        "axis": [1, 0, 0], "gap": 0.03, "stiffness": 1e6, "damping": 1e3, "side": ")") + side + "\" }",
                      pos);
  };
  Probe in(scene("[0.02, 0, 0]", "both"));
  EXPECT_EQ(in.ch("g.normal_force")[0], 0);
  Probe pos(scene("[0.05, 0, 0]", "both"));
  EXPECT_NEAR(pos.ch("g.normal_force")[0], 1e6 * 0.02, 1e-6);
  EXPECT_NEAR(pos.load("b").force.x(), -2e4, 1e-6);
  Probe neg(scene("[-0.05, 0, 0]", "both"));
  EXPECT_NEAR(neg.load("b").force.x(), 2e4, 1e-6);
  Probe one(scene("[-0.05, 0, 0]", "positive"));  // anti-lift: acts only beyond +gap
  EXPECT_EQ(one.ch("g.normal_force")[0], 0);
  Probe sep(scene("[0.05, 0, 0]", "both"));
  sep.set_velocity("b", {-100, 0, 0});  // separating fast: damping may not pull it back
  EXPECT_EQ(sep.ch("g.normal_force")[0], 0);
}

TEST(Clearance, AxisTurnsWithTheGuidingBody) {
  Probe p(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "euler_zyx_deg": [90, 0, 0] } },
                { "name": "b", "type": "point_mass", "mass": 1, "position": [0, 0.1, 0] } ],
    "forces": [ { "name": "g", "type": "clearance", "from": "a", "to": "b", "axis": [1, 0, 0],
                  "gap": 0.05, "stiffness": 1e4 } ] })");
  // Body x points along world y after the 90 deg yaw: d = 0.1, force 1e4 * 0.05 along -y.
  EXPECT_NEAR(p.ch("g.extension")[0], 0.1, 1e-12);
  EXPECT_NEAR(p.load("b").force.y(), -500, 1e-9);
  EXPECT_NEAR(p.net_force().norm(), 0, 1e-9);
  EXPECT_NEAR(p.net_moment_about_origin().norm(), 0, 1e-9);
}

TEST(Bushing, TranslationalAndRotationalStiffness) {
  // body2 displaced by (0.01, 0, 0) and rotated 0.02 rad about z relative to body1.
  Probe p(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1], "position": [1, 0, 0] } ],
    "forces": [ { "name": "k", "type": "bushing", "body1": "a", "body2": "b", "at": [1, 0, 0],
                  "stiffness": [100, 200, 300, 10, 20, 30], "damping": [1, 1, 1, 1, 1, 1] } ] })");
  const BodyDef& b = p.model->bodies[p.model->body_index.at("b")];
  p.y[b.state_offset] += 0.01;
  const Quat q(Eigen::AngleAxisd(0.02, Vec3::UnitZ()));
  p.y[b.state_offset + 3] = q.w(), p.y[b.state_offset + 6] = q.z();
  p.y[b.state_offset + rigid_layout::w + 1] = 0.5;  // relative angular rate about y
  EXPECT_NEAR(p.ch("k.force")[0], -1.0, 1e-12);
  EXPECT_NEAR(p.ch("k.rotation")[2], 0.02, 1e-12);
  const auto M = p.ch("k.moment");
  EXPECT_NEAR(M[2], -30 * 0.02, 1e-12);
  // Rotational damping on the relative rate in body1 axes: b spins at 0.5 rad/s
  // about its own y axis, which is turned 0.02 rad about z.
  EXPECT_NEAR(M[1], -1 * 0.5 * std::cos(0.02), 1e-12);
  EXPECT_NEAR(M[0], 1 * 0.5 * std::sin(0.02), 1e-12);
  EXPECT_NEAR(p.net_force().norm(), 0, 1e-12);
  EXPECT_NEAR(p.net_moment_about_origin().norm(), 0, 1e-12);
}

TEST(Bushing, LargeRotationAboutOneAxisIsExact) {
  Probe p(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "euler_zyx_deg": [0, 30, 0] } },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "euler_zyx_deg": [0, 30, 0] } } ],
    "forces": [ { "name": "k", "type": "bushing", "body1": "a", "body2": "b",
                  "stiffness": [0, 0, 0, 0, 0, 5] } ] })");
  const BodyDef& b = p.model->bodies[2];
  // Turn b by 1.2 rad about body a's z axis.
  const Quat qa(p.model->bodies[1].orientation);
  const Quat qb = qa * Quat(Eigen::AngleAxisd(1.2, Vec3::UnitZ()));
  p.y[b.state_offset + 3] = qb.w(), p.y[b.state_offset + 4] = qb.x();
  p.y[b.state_offset + 5] = qb.y(), p.y[b.state_offset + 6] = qb.z();
  EXPECT_NEAR(p.ch("k.rotation")[2], 1.2, 1e-12);
  const Vec3 M = Vec3(p.ch("k.moment").data());
  EXPECT_NEAR((M - qa.toRotationMatrix() * Vec3(0, 0, -6)).norm(), 0, 1e-12);
}

TEST(Contact, NormalForceFrictionAndNoPull) {
  const std::string scene = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "box", "type": "rigid", "mass": 10, "shape": { "box": [2, 2, 2] }, "position": [0, 0, 0.999] } ],
    "forces": [ { "name": "c", "type": "contact", "body": "box", "points": [[1, 1, -1], [-1, 1, -1], [0, 0, 1]],
                  "surface": { "body": "ground", "normal": [0, 0, 1] },
                  "stiffness": 1e6, "damping": 100, "friction": 0.3, "friction_velocity": 1e-3 } ] })";
  Probe p(scene);
  // Two points 1 mm deep: N = 1e3 each; the top point is clear.
  EXPECT_NEAR(p.ch("c.normal_force")[0], 2000, 1e-6);
  EXPECT_NEAR(p.ch("c.points_in_contact")[0], 2, 0);
  EXPECT_NEAR(p.ch("c.penetration")[0], 1e-3, 1e-12);
  p.set_velocity("box", {1, 0, 0});  // sliding: friction mu N tanh(1/1e-3) = 0.3 N
  const auto F = p.ch("c.force");
  EXPECT_NEAR(F[0], -0.3 * 2000, 1e-6);
  p.set_velocity("box", {0, 0, 100});  // leaving fast: k d - c v < 0 is clipped to zero
  EXPECT_EQ(p.ch("c.normal_force")[0], 0);
}

TEST(Contact, PlaneOnAMovingTiltedBody) {
  Probe p(R"({ "gravity": [0, 0, 0],
    "motions": { "m": { "type": "harmonic", "heave": [ { "amplitude": 0.5, "period": 10, "phase_deg": 90 } ] } },
    "bodies": [ { "name": "deck", "type": "kinematic", "motion": "m", "orientation": { "euler_zyx_deg": [0, 0, 10] } },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [0, 0, 0.49] } ],
    "forces": [ { "name": "c", "type": "contact", "body": "p", "points": [[0, 0, 0]],
                  "surface": { "body": "deck" }, "stiffness": 1000 } ] })");
  // Deck at z = 0.5 (heave sin(90 deg)), rolled 10 deg: depth along its normal = 0.01 cos(10 deg).
  const double pen = 0.01 * std::cos(10 * M_PI / 180);
  EXPECT_NEAR(p.ch("c.penetration")[0], pen, 1e-12);
  const Vec3 n = euler_zyx_to_matrix(0, 0, 10 * M_PI / 180) * Vec3::UnitZ();
  EXPECT_NEAR((Vec3(p.ch("c.force").data()) - 1000 * pen * n).norm(), 0, 1e-9);
}

TEST(External, ComponentsFromNumbersExpressionsAndMotions) {
  Probe p(R"({ "gravity": [0, 0, 0], "parameters": { "F": 7 },
    "motions": { "ramp": { "type": "expr", "value": "100*t" } },
    "bodies": [ { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "euler_zyx_deg": [90, 0, 0] } } ],
    "forces": [ { "name": "e", "type": "external", "body": "b", "point": [1, 0, 0],
                  "force": [0, 0, "=F"], "moment": ["ramp", 0, 0], "frame": "body" } ] })");
  const auto F = p.ch("e.force", 0.5), M = p.ch("e.moment", 0.5);
  EXPECT_NEAR(F[2], 7, 1e-12);
  EXPECT_NEAR(M[1], 50, 1e-9);  // body x is world y after the yaw
  // The force at body point (1,0,0) = world (0,1,0) adds (0,1,0) x (0,0,7) = (7,0,0).
  EXPECT_NEAR(p.load("b").moment.x(), 7, 1e-9);
}

TEST(ShockAbsorberElement, FollowsTheCharacteristicInTensionOnly) {
  const AbsorberCharacteristic law(97.5e3, 1.4 * 97.5e3, 0.02, 0.52, 1.1);
  Probe p(two_points(R"({ "name": "sa", "type": "shock_absorber", "from": "a", "to": "b", "free_length": 2.7,
      "S1": 97500, "S2": 136500, "delta1": 0.02, "delta2": 0.52 })"));
  EXPECT_NEAR(p.ch("sa.tension")[0], law.force(0.3), 1e-6);
  Probe slack(two_points(R"({ "name": "sa", "type": "shock_absorber", "from": "a", "to": "b", "free_length": 3.2,
      "S1": 97500, "S2": 136500, "delta1": 0.02, "delta2": 0.52 })"));
  EXPECT_EQ(slack.ch("sa.tension")[0], 0);
}
