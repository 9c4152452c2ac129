// Sheaves on a rope's path (radius, efficiency, capstan friction) and a point
// mass on a prismatic joint, against hand calculations: the tension ratio
// over a running sheave (1/eta, exp(mu theta)), the line pull of a 4-fall
// reeving, the rope's length over a rounded sheave (straight parts plus
// r theta), the old results bit for bit without losses; a point mass sliding
// down an incline (g sin(theta), normal reaction m g cos(theta)), its static
// offset on a spring along the axis, and a prescribed slide.
#include <cmath>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

constexpr double kPi = 3.14159265358979323846;

using test::Probe;

// A load hanging 5 m below a sheave at the origin, the winch 10 m to the side
// (the rope turns 90 degrees), stretched by 1 cm.
std::string one_sheave(const std::string& sheave, const std::string& extra = "") {
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 100, "position": [0, 0, -5] } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[-10, 0, 0], )" + sheave + R"(, "load"],
                  "EA": 1e7, "length": 14.99 )" + extra + " } ] }";
}

}  // namespace

// Hoisting at 0.1 m/s: the winch side carries T_load / eta (less by
// tanh(0.1/0.01) = 1 - 4.1e-9 of the log ratio: 2.2e-10 on the ratio,
// tolerance 5e-10). The elastic tension EA (l - L)/L is the length-weighted
// mean (10 T_winch + 5 T_load)/15. Rounding only elsewhere: 1e-12 relative.
TEST(Sheave, EfficiencyRaisesTheTensionOnTheSideTheRopeRunsTo) {
  Probe p(one_sheave(R"({ "point": [0, 0, 0], "efficiency": 0.95 })"));
  p.set_velocity("load", {0, 0, 0.1});
  const auto T = p.ch("r.segment_tension");
  ASSERT_EQ(T.size(), 2u);
  const double Tbar = 1e7 * 0.01 / 14.99;
  EXPECT_NEAR(T[0] / T[1], 1 / 0.95, 5e-10);
  EXPECT_NEAR(p.ch("r.tension")[0], Tbar, 1e-12 * Tbar);
  EXPECT_NEAR((10 * T[0] + 5 * T[1]) / 15, Tbar, 1e-12 * Tbar);
  EXPECT_NEAR(p.load("load").force.z(), T[1], 1e-12 * Tbar);  // the load feels the last segment
  EXPECT_NEAR(p.ch("r.force")[2], T[1], 1e-12 * Tbar);
  // Lowering: the loss reverses, the load side is the higher one.
  p.set_velocity("load", {0, 0, -0.1});
  const auto Tl = p.ch("r.segment_tension");
  EXPECT_NEAR(Tl[1] / Tl[0], 1 / 0.95, 5e-10);
  // At rest the rope sits between the two limits: equal tensions.
  p.set_velocity("load", {0, 0, 0});
  const auto T0 = p.ch("r.segment_tension");
  EXPECT_NEAR(T0[0], Tbar, 1e-12 * Tbar);
  EXPECT_NEAR(T0[1], Tbar, 1e-12 * Tbar);
}

// Capstan (Euler-Eytelwein) on a point sheave: the wrap is the 90 degree
// deflection, T_winch/T_load = exp(mu pi/2).
TEST(Sheave, CapstanFrictionOnThePointSheavesDeflection) {
  Probe p(one_sheave(R"({ "point": [0, 0, 0], "friction": 0.2 })"));
  p.set_velocity("load", {0, 0, 0.5});  // tanh(50) = 1 in double
  const auto T = p.ch("r.segment_tension");
  EXPECT_NEAR(T[0] / T[1], std::exp(0.2 * kPi / 2), 1e-14);
}

// A rounded sheave (r = 0.5 m at the origin): the lead arrives horizontally
// at its top (winch at z = r), the fall leaves its side (load at x = r). The
// rope is tangent there: l = 10 + (pi/2) r + 5, the default length; the wrap
// is exactly 90 degrees (capstan ratio exp(mu pi/2)); on the sheave body the
// two tensions at the tangent points give the net force (-T_in, 0, -T_out)
// and the bearing moment r (T_out - T_in) about the axis.
TEST(Sheave, RadiusAddsTheArcAndTheRopeIsTangent) {
  const std::string scene = R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "pulley", "type": "rigid", "mass": 10, "inertia": [1, 1, 1], "position": [0, 0, 0] },
                { "name": "load", "type": "point_mass", "mass": 100, "position": [0.5, 0, -5] } ],
    "forces": [ { "name": "r", "type": "rope", "EA": 1e7, LENGTH
                  "path": [[-10, 0, 0.5], { "point": "pulley", "radius": 0.5, "friction": 0.3 }, "load"] } ] })";
  const double l0 = 15 + kPi / 4;
  {
    Probe p(std::string(scene).replace(scene.find("LENGTH"), 6, ""));
    EXPECT_NEAR(p.ch("r.length")[0], l0, 1e-12 * l0);
    EXPECT_NEAR(p.ch("r.unstretched_length")[0], l0, 1e-12 * l0);  // default: the initial path, arc included
    EXPECT_NEAR(p.ch("r.tension")[0], 0, 1e-6);  // l = L to rounding: EA/L * 1e-15 m
  }
  Probe p(std::string(scene).replace(scene.find("LENGTH"), 6, "\"length\": 15.5,"));
  p.set_velocity("load", {0, 0, 0.5});
  const auto T = p.ch("r.segment_tension");
  EXPECT_NEAR(T[0] / T[1], std::exp(0.3 * kPi / 2), 1e-14);
  EXPECT_NEAR(p.ch("r.tension")[0], 1e7 * (l0 - 15.5) / 15.5, 1e-7);  // 1e-12 of 1.9e5 N
  const BodyLoad& s = p.load("pulley");
  EXPECT_NEAR(s.force.x(), -T[0], 1e-9);
  EXPECT_NEAR(s.force.z(), -T[1], 1e-9);
  EXPECT_NEAR(s.moment.y(), 0.5 * (T[1] - T[0]), 1e-9);
  EXPECT_NEAR(p.load("load").force.x(), 0, 1e-9);  // the fall hangs plumb from the sheave's side
}

// Without a loss and a radius a sheave entry is the old frictionless point:
// the same numbers to the last bit, at the start and after a second of
// swinging (rk4) with payout and damping.
TEST(Sheave, LosslessPointSheaveGivesTheOldResultsBitForBit) {
  const auto scene = [](const std::string& mid) {
    return R"({ "gravity": [0, 0, -9.81],
      "motions": { "pay": { "type": "expr", "value": "-0.3*t", "rate": "-0.3" } },
      "bodies": [ { "name": "load", "type": "point_mass", "mass": 100, "position": [1, 0.5, -5] } ],
      "forces": [ { "name": "r", "type": "rope", "path": [[-10, 0, 0], )" + mid + R"(, "load"],
                    "EA": 1e7, "damping": 2e4, "length": 16, "payout": "pay" } ],
      "analysis": [ { "type": "dynamic", "t_end": 1, "solver": { "type": "rk4", "dt": 1e-3 } } ] })";
  };
  auto plain = test::compile_ok(scene("[0, 0, 0]"));
  for (const char* mid : {R"({ "point": [0, 0, 0] })", R"({ "point": [0, 0, 0], "radius": 0, "efficiency": 1 })",
                          R"({ "point": [0, 0, 0], "friction": 0 })"}) {
    auto m = test::compile_ok(scene(mid));
    ASSERT_TRUE(plain && m);
    const auto a = test::integrate(*plain, 0.5), b = test::integrate(*m, 0.5);
    ASSERT_TRUE(a.result.ok && b.result.ok);
    EXPECT_EQ(a.rec.y.back(), b.rec.y.back()) << mid;
    System sa(*plain), sb(*m);
    EXPECT_EQ(test::channel_value(sa, "r.tension", 1, a.rec.y.back()),
              test::channel_value(sb, "r.tension", 1, b.rec.y.back())) << mid;
  }
}

// Four falls between two fixed upper sheaves A, B (z = 10) and two lower
// sheaves a, b on a block (z = 0), all r = 0.5 m and efficiency eta, placed
// so that every fall hangs plumb: lead from the drum up to A, A -> a -> B ->
// b -> dead end on the boom. Hoisting, the rope runs towards the drum, so
// over each sheave the tension rises by 1/eta towards it: from the dead end
// the falls carry T1, T1/eta, T1/eta^2, T1/eta^3 and the lead F = T1/eta^4.
// The block holds W = T1 (1 + 1/eta + 1/eta^2 + 1/eta^3), so
//   F = W (1 - eta) / (eta (1 - eta^4))    (= W / 4 for eta = 1),
// the usual reeving formula F = W / (n E), E = (1 - eta^n)/(n (1 - eta)) eta.
// Lowering reverses it: F = W eta^4 (1 - eta) / (1 - eta^4). Geometry: the
// length is 15 (lead) + 4 x 10 (falls) + 4 half turns pi r = 55 + 2 pi.
// Tolerances: the sweeps stop once no tangent point moves more than
// 1e-13 (1 + |x|) = 1e-12 m, and the length is stationary in the tangent
// points, so it is exact to rounding (1e-12 m); the falls are plumb to
// 1e-13 m in 10 m (1e-14 W across); ratios and forces to rounding (1e-14 W).
TEST(Sheave, FourFallReevingGivesTheReevingEfficiency) {
  const double eta = 0.96;
  Probe p(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "block", "type": "rigid", "mass": 500, "inertia": [10, 10, 10], "position": [2, 0, 0] } ],
    "forces": [ { "name": "hoist", "type": "rope", "EA": 1e9, "length": 61.2,
      "path": [ [-0.5, 0, -5],
                { "point": [0, 0, 10], "radius": 0.5, "efficiency": 0.96 },
                { "point": { "body": "block", "point": [-1, 0, 0] }, "radius": 0.5, "efficiency": 0.96 },
                { "point": [2, 0, 10], "radius": 0.5, "efficiency": 0.96 },
                { "point": { "body": "block", "point": [1, 0, 0] }, "radius": 0.5, "efficiency": 0.96 },
                [3.5, 0, 10] ] } ] })");
  const double l0 = 55 + 2 * kPi;
  EXPECT_NEAR(p.ch("hoist.length")[0], l0, 1e-12);
  p.set_velocity("block", {0, 0, 0.2});  // hoisting
  const auto T = p.ch("hoist.segment_tension");
  ASSERT_EQ(T.size(), 5u);
  const double W = p.load("block").force.z();
  EXPECT_NEAR(W, T[1] + T[2] + T[3] + T[4], 1e-14 * W);
  EXPECT_NEAR(p.load("block").force.x(), 0, 1e-14 * W);  // plumb falls
  EXPECT_NEAR(T[0], W * (1 - eta) / (eta * (1 - std::pow(eta, 4))), 1e-14 * W);
  for (int k = 1; k < 5; ++k) EXPECT_NEAR(T[k - 1] / T[k], 1 / eta, 1e-14);
  const double Tbar = 1e9 * (l0 - 61.2) / 61.2;  // mean over the length: lead 15, falls 10, arcs pi r
  EXPECT_NEAR(p.ch("hoist.tension")[0], Tbar, 1e-12 * Tbar);
  p.set_velocity("block", {0, 0, -0.2});  // lowering
  const auto Tl = p.ch("hoist.segment_tension");
  const double Wl = p.load("block").force.z();
  EXPECT_NEAR(Tl[0], Wl * std::pow(eta, 4) * (1 - eta) / (1 - std::pow(eta, 4)), 1e-14 * Wl);
}

// Lifting a 1 t load at a constant speed by hauling in 0.2 m/s at the winch
// (dynamic run, rk4): once the start-up transient has died out (damping
// ratio about 0.6 at omega = 82 rad/s: exp(-98) after 2 s), the load does
// not accelerate, its side carries m g and the winch side m g / eta.
// The load's speed: a real rope hauled in at 0.2 m/s (unstretched) enters
// the fall at the fall's strain a = T1/EA = m g/EA, so the load rises at
// 0.2 (1 + a). The element does not track the material (L is split by the
// current segment lengths) but gives the same to first order:
// differentiating l - L = L (Tbar - c e')/EA, Tbar = T1 (10/eta + s)/l,
// s' = L' (1 + a/(1 + c L'/EA) + a^2 (k - 1)^2 + ...), k = (10/eta + s)/l;
// the c L'/EA = -2e-4 is the rope's damping on its total elongation rate
// (the old rope law, lossless sheaves alike). The second-order remainder
// 0.2 a^2 (k - 1)^2 is 8e-13 m/s (tolerance 1e-11). m g to 1e-9 relative
// (what is left of the transient and of that remainder is far below it).
TEST(Sheave, LiftingAtConstantSpeedNeedsTheLinePullOverEta) {
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "motions": { "haul": { "type": "expr", "value": "-0.2*t", "rate": "-0.2" } },
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 1000, "position": [0, 0, -5] } ],
    "forces": [ { "name": "r", "type": "rope", "path": [[-10, 0, 0], { "point": [0, 0, 0], "efficiency": 0.97 }, "load"],
                  "EA": 1e8, "damping": 1e5, "length": 14.9985, "payout": "haul" } ],
    "analysis": [ { "type": "dynamic", "t_end": 2, "solver": { "type": "rk4", "dt": 1e-4 } } ] })");
  ASSERT_TRUE(m);
  const auto r = test::integrate(*m, 1.0);
  ASSERT_TRUE(r.result.ok) << r.result.message;
  System sys(*m);
  const auto& y = r.rec.y.back();
  const auto T = test::channel_value(sys, "r.segment_tension", 2, y);
  EXPECT_NEAR(y[5], 0.2 * (1 + 9810 / 1e8 / (1 - 0.2 * 1e5 / 1e8)), 1e-11);  // v_z of the load
  EXPECT_NEAR(T[1], 1000 * 9.81, 1e-9 * 9810);
  EXPECT_NEAR(T[0] / T[1], 1 / 0.97, 1e-14);
}

TEST(Sheave, ErrorsNameTheEntry) {
  const std::string e = test::compile_errors(R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 1, "position": [0, 0, -5] } ],
    "forces": [
      { "name": "a", "type": "rope", "EA": 1, "path": [{ "point": [-10, 0, 0], "efficiency": 0.9 }, [0, 0, 0], "load"] },
      { "name": "b", "type": "rope", "EA": 1, "path": [[-10, 0, 0], { "point": [0, 0, 0], "efficiency": 0.9, "friction": 0.1 }, "load"] },
      { "name": "c", "type": "rope", "EA": 1, "parts": [1, 2], "path": [[-10, 0, 0], { "point": [0, 0, 0], "radius": 0.2 }, "load"] },
      { "name": "d", "type": "rope", "EA": 1, "path": [[0, 0, 5], { "point": [0, 0, 0], "radius": 0.2 }, "load"] },
      { "name": "e", "type": "rope", "EA": 1, "path": [[0, 0, 5], { "point": "lod", "radiu": 0.2 }, 42] } ] })");
  EXPECT_NE(e.find("/forces/0/path/0: the rope's ends are not sheaves"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/1/path/1/friction: a sheave's loss is an efficiency or a friction"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/2/path/1: a sheave with a radius or a loss takes single falls"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/3/path/1: the rope runs straight on or turns straight back"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/4/path/1/radiu"), std::string::npos) << e;
  EXPECT_NE(e.find("/forces/4/path/1/point: no body named 'lod'"), std::string::npos) << e;  // besides the bad key
  EXPECT_NE(e.find("/forces/4/path/2"), std::string::npos) << e;
}

// ---- a point mass on a prismatic joint --------------------------------------

namespace {

// A 2 kg point mass on a prismatic joint to ground along the incline
// axis = (cos 30, 0, -sin 30) (pointing downhill), gravity 9.81.
std::string incline(const std::string& extra_joints, const std::string& forces, const std::string& analysis) {
  return R"JSON({ "gravity": [0, 0, -9.81],
    "parameters": { "th": "=30*pi/180" },
    "motions": { "s": { "type": "expr", "value": "0.5*t^2", "rate": "t", "acceleration": "1" } },
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 2, "position": [0, 0, 0] } ],
    "joints": [ { "name": "slide", "type": "prismatic", "body1": "ground", "body2": "m",
                  "at": ["=-3*cos(th)", 0, "=3*sin(th)"], "axis": ["=cos(th)", 0, "=-sin(th)"] } )JSON" +
         extra_joints + R"JSON( ],
    "forces": [ )JSON" + forces + R"JSON( ],
    "analysis": [ )JSON" + analysis + " ] }";
}
const double th = 30 * kPi / 180, g = 9.81;
const Vec3 axis(std::cos(th), 0, -std::sin(th)), normal(std::sin(th), 0, std::cos(th));

}  // namespace

// Released at rest: s = g sin(th) t^2 / 2 along the axis (rk4 integrates a
// constant acceleration exactly: rounding over 2000 steps, 1e-11 m); the joint holds the
// mass with m g cos(th) along the incline's normal and no moment. The drift
// off the line stays at the projection's tolerance (1e-11 m).
TEST(PointMassPrismatic, SlidesDownAnInclineWithGSinTheta) {
  auto m = test::compile_ok(incline("", "", R"JSON({ "type": "dynamic", "t_end": 2, "solver": { "type": "rk4", "dt": 1e-3 } })JSON"));
  ASSERT_TRUE(m);
  ASSERT_EQ(m->constraints.size(), 1u);
  EXPECT_EQ(m->constraints[0]->rows(), 2);  // only the rows across the axis
  const auto r = test::integrate(*m, 1.0);
  ASSERT_TRUE(r.result.ok) << r.result.message;
  const auto& y = r.rec.y.back();
  const Vec3 x(y[0], y[1], y[2]);
  EXPECT_NEAR(x.dot(axis), 0.5 * g * std::sin(th) * 4, 1e-11);
  const double drift = (x - x.dot(axis) * axis).norm();
  EXPECT_LT(drift, 1e-11);
  RecordProperty("drift_m", std::to_string(drift));
  System sys(*m);
  const auto R = test::channel_value(sys, "slide.reaction", 2, y);
  const auto M = test::channel_value(sys, "slide.moment", 2, y);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(R[i], 2 * g * std::cos(th) * normal[i], 1e-9);
    EXPECT_NEAR(M[i], 0, 1e-12);
  }
}

// A spring along the axis from the joint's 'at' point (3 m uphill), free
// length 3 m, k = 1000 N/m: the static offset m g sin(th)/k = 9.81 mm
// downhill. The static stage stops at a residual force below 1e-10 of the
// weight (19.6 N): 2e-9 N, i.e. 2e-12 m on the spring.
TEST(PointMassPrismatic, SpringAlongTheAxisGivesTheStaticOffset) {
  auto m = test::compile_ok(incline("", R"JSON({ "name": "k", "type": "spring_damper", "from": ["=-3*cos(th)", 0, "=3*sin(th)"],
    "to": "m", "stiffness": 1000, "free_length": 3 })JSON", R"JSON({ "type": "static", "tolerance": 1e-10 })JSON"));
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  const StaticResult r = test::solve_static(*m, sys, y);
  ASSERT_TRUE(r.ok) << r.message;
  const Vec3 x(y[0], y[1], y[2]);
  EXPECT_NEAR(x.dot(axis), 2 * g * std::sin(th) / 1000, 2e-12);
  EXPECT_NEAR((x - x.dot(axis) * axis).norm(), 0, 1e-11);
}

// A prescribed slide s = t^2/2 (s'' = 1 m/s^2) on the point mass's joint: at
// t = 2 s the mass is 2 m down the axis, and the drive pushes m (1 - g sin(th))
// along it (gravity already gives g sin(th)).
TEST(PointMassPrismatic, PrescribedSlideDrivesIt) {
  auto m = test::compile_ok(incline(R"JSON(, { "name": "drive", "type": "prescribed", "joint": "slide", "motion": "s" })JSON", "",
                                    R"JSON({ "type": "dynamic", "t_end": 2, "solver": { "type": "rk4", "dt": 1e-3 } })JSON"));
  ASSERT_TRUE(m);
  const auto r = test::integrate(*m, 1.0);
  ASSERT_TRUE(r.result.ok) << r.result.message;
  const auto& y = r.rec.y.back();
  const Vec3 x(y[0], y[1], y[2]);
  EXPECT_NEAR(x.dot(axis), 2, 1e-11);  // rk4: exact for s'' = const, rounding
  System sys(*m);
  EXPECT_NEAR(test::channel_value(sys, "drive.reaction", 2, y)[0], 2 * (1 - g * std::sin(th)), 1e-9);
  EXPECT_NEAR(test::channel_value(sys, "slide.reaction", 2, y)[0], 2 * g * std::cos(th) * normal[0], 1e-9);
}

TEST(PointMassPrismatic, OtherJointsOnAPointMassAreRefusedWithTheReason) {
  const std::string e = test::compile_errors(R"JSON({
    "bodies": [ { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 1] },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [1, 0, 0] } ],
    "joints": [ { "name": "h", "type": "revolute", "body1": "b", "body2": "p", "at": [1, 0, 0] },
                { "name": "f", "type": "fixed", "body1": "b", "body2": "p", "at": [1, 0, 0] },
                { "name": "s", "type": "prismatic", "body1": "p", "body2": "b", "at": [1, 0, 0] },
                { "name": "o", "type": "prismatic", "body1": "b", "body2": "p", "at": [0, 0, 0], "axis": [0, 1, 0] } ] })JSON");
  EXPECT_NE(e.find("/joints/0/body2: a point mass on a revolute joint is a spherical joint"), std::string::npos) << e;
  EXPECT_NE(e.find("/joints/1/body2: a point mass has no attitude to fix"), std::string::npos) << e;
  EXPECT_NE(e.find("/joints/2/body1: a line fixed in a point mass has no direction"), std::string::npos) << e;
  EXPECT_NE(e.find("/joints/3/at: a point mass on a prismatic joint must lie on the joint's line"), std::string::npos) << e;
}

// The seed's absorber sheave: a point-mass sheave (efficiency 0.95) on a
// horizontal prismatic joint, held by a spring of k = 1e5 N/m along the
// axis; the rope runs in horizontally from the winch and down to a 1 t load.
// At rest the rope carries m g on both sides (no loss without motion), so
// the spring takes m g: offset -m g/k = -98.1 mm; the joint holds the
// sheave up with m g, and the load hangs below it. Static stage to 1e-10 of
// the weight (1e-6 N): 1e-11 m on the spring; the load's x follows the
// sheave to the rope's angle, 1e-6 N over T/l = 2e3 N/m: 1e-9 m.
TEST(PointMassPrismatic, AbsorberSheaveSlidingOnItsJoint) {
  auto m = test::compile_ok(R"JSON({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "sheave", "type": "point_mass", "mass": 10, "position": [0, 0, 0] },
                { "name": "load", "type": "point_mass", "mass": 1000, "position": [0, 0, -5] } ],
    "joints": [ { "name": "slide", "type": "prismatic", "body1": "ground", "body2": "sheave", "axis": [1, 0, 0] } ],
    "forces": [ { "name": "absorber", "type": "spring_damper", "from": [5, 0, 0], "to": "sheave",
                  "stiffness": 1e5, "free_length": 5 },
                { "name": "hoist", "type": "rope", "EA": 1e8,
                  "path": [[-10, 0, 0], { "point": "sheave", "efficiency": 0.95 }, "load"] } ],
    "analysis": [ { "type": "static", "tolerance": 1e-10 } ] })JSON");
  ASSERT_TRUE(m);
  System sys(*m);
  std::vector<double> y = sys.initial_state();
  const StaticResult r = test::solve_static(*m, sys, y);
  ASSERT_TRUE(r.ok) << r.message;
  const double W = 1000 * g;
  EXPECT_NEAR(y[0], -W / 1e5, 1e-11);                 // sheave x
  EXPECT_NEAR(y[2], 0, 1e-12);                        // on the joint's line
  EXPECT_NEAR(y[6], y[0], 1e-9);                      // the load plumb below it
  const auto T = test::channel_value(sys, "hoist.segment_tension", 0, y);
  EXPECT_NEAR(T[0], W, 1e-6);
  EXPECT_NEAR(T[1], W, 1e-6);
  const auto R = test::channel_value(sys, "slide.reaction", 0, y);
  EXPECT_NEAR(R[2], W + 10 * g, 1e-6);  // the rope's pull down on the sheave and its weight
  EXPECT_NEAR(R[0], 0, 1e-9);           // nothing along the free axis
}

// The rate of the rope's length l' that the damping acts on, against central
// differences of the length channel along the motion: two rounded sheaves
// on moving, spinning bodies and a moving load, in the sheaves' plane and
// with fleet angles of about 2 degrees (where l is not stationary in the
// tangent points, so the material-point rate would miss r phi' (1 - cos f):
// 1e-3 m/s here, tried). The element differences l itself over 1e-5 of the
// smallest radius: rounding 1e-16 l/h = 5e-10 m/s, the test's differences
// (h = 1e-5 s) 2e-10 m/s, truncation below both: tolerance 1e-8 m/s.
namespace {
double rate_error(const std::string& s1_pos, const std::string& load_pos) {
  const std::string rope = R"JSON("EA": 1e7, "length": 20,
      "path": [[-10, 0, 0.3], { "point": "s1", "radius": 0.5 }, { "point": "s2", "radius": 0.4 }, "load"])JSON";
  auto m = test::compile_ok(R"JSON({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "s1", "type": "rigid", "mass": 1, "inertia": [1, 1, 1], "position": )JSON" + s1_pos + R"JSON(,
                  "velocity": [0.1, 0, 0.3], "angular_velocity": [0, 2, 0] },
                { "name": "s2", "type": "rigid", "mass": 1, "inertia": [1, 1, 1], "position": [3, 0, -4],
                  "velocity": [0, 0, 0.2], "angular_velocity": [0, -1, 0] },
                { "name": "load", "type": "point_mass", "mass": 1, "position": )JSON" + load_pos + R"JSON(, "velocity": [0.2, 0, -0.1] } ],
    "forces": [ { "name": "a", "type": "rope", )JSON" + rope + R"JSON( },
                { "name": "b", "type": "rope", "damping": 1e3, )JSON" + rope + R"JSON( } ] })JSON");
  if (!m) return 1e9;
  System sys(*m);
  std::vector<double> y = sys.initial_state(), yd(y.size());
  sys.rhs(0, y.data(), yd.data());
  const double ldot = (test::channel_value(sys, "b.tension", 0, y)[0] - test::channel_value(sys, "a.tension", 0, y)[0]) / 1e3;
  const double h = 1e-5;
  std::vector<double> yp = y, ym = y;
  for (std::size_t i = 0; i < y.size(); ++i) yp[i] += h * yd[i], ym[i] -= h * yd[i];
  const double fd = (test::channel_value(sys, "a.length", 0, yp)[0] - test::channel_value(sys, "a.length", 0, ym)[0]) / (2 * h);
  EXPECT_GT(std::abs(fd), 0.1);  // the motion does change the length
  return std::abs(ldot - fd);
}
}  // namespace

TEST(Sheave, RateOfLengthFollowsTheGeometry) {
  EXPECT_LT(rate_error("[0, 0, 0]", "[4, 0, -9]"), 1e-8);
  EXPECT_LT(rate_error("[0, 0.3, 0]", "[4, 0.6, -9]"), 1e-8);  // fleet angles
}
