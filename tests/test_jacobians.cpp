// Analytic element Jacobians (ForceElement::jacobian, System::load_jacobian)
// against central finite differences of the same loads, and the implicit
// solvers with `jacobian: "analytic"` against `"fd"`.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

// The load Jacobians of System::load_jacobian as dense matrices over the velocity coordinates.
struct DenseSink : JacobianSink {
  const System& sys;
  Eigen::MatrixXd K, C;
  explicit DenseSink(const System& s) : sys(s), K(Eigen::MatrixXd::Zero(s.velocity_size(), s.velocity_size())), C(K) {}
  int n(int b) const { return sys.model().bodies[b].kind == BodyKind::Rigid ? 6 : 3; }
  void add(int i, int j, const Mat6& Kb, const Mat6& Cb) override {
    const int oi = sys.velocity_offset(i), oj = sys.velocity_offset(j);
    K.block(oi, oj, n(i), n(j)) += Kb.topLeftCorner(n(i), n(j));
    C.block(oi, oj, n(i), n(j)) += Cb.topLeftCorner(n(i), n(j));
  }
};

// The loads of the analytic elements alone: all loads minus those without them.
Eigen::VectorXd analytic_loads(System& sys, const std::vector<double>& y) {
  const int nu = sys.velocity_size();
  Eigen::VectorXd all(nu), rest(nu);
  sys.static_forces(0, y.data(), all.data());
  sys.skip_analytic(true);
  sys.static_forces(0, y.data(), rest.data());
  sys.skip_analytic(false);
  return all - rest;
}

// Moves the model's initial state by random displacements (translations up to
// `dr`, rotations up to `dth` rad per axis) and gives random velocities (up to
// 1 m/s, 1 rad/s): springs stretched, sheared and twisted, everything moving.
std::vector<double> random_state(System& sys, unsigned seed, double dr, double dth) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> y = sys.initial_state();
  const int nu = sys.velocity_size();
  std::vector<double> dq(nu), u(nu);
  const Model& m = sys.model();
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    if (!m.bodies[b].dynamic()) continue;
    const int o = sys.velocity_offset(int(b)), k = m.bodies[b].kind == BodyKind::Rigid ? 6 : 3;
    for (int i = 0; i < k; ++i) dq[o + i] = (i < 3 ? dr : dth) * U(gen), u[o + i] = U(gen);
  }
  sys.displace(y.data(), dq.data(), 1.0);
  sys.set_velocities(y.data(), u.data());
  return y;
}

struct Errors {
  double k = 0, c = 0;      // largest |analytic - FD| / largest |analytic entry|
  double kmax = 0, cmax = 0;
};

// Central differences with step h of the analytic elements' loads in the
// solvers' coordinates (displace for dq, set_velocities for u).
Errors compare(System& sys, const std::vector<double>& y, double h) {
  const int nu = sys.velocity_size();
  DenseSink an(sys);
  sys.load_jacobian(0, y.data(), an);
  Eigen::MatrixXd Kfd(nu, nu), Cfd(nu, nu);
  std::vector<double> e(nu, 0.0), yp, u(nu);
  for (int c = 0; c < nu; ++c) {
    e[c] = h;
    yp = y, sys.displace(yp.data(), e.data(), 1.0);
    const Eigen::VectorXd fp = analytic_loads(sys, yp);
    yp = y, sys.displace(yp.data(), e.data(), -1.0);
    Kfd.col(c) = (fp - analytic_loads(sys, yp)) / (2 * h);
    e[c] = 0;
    sys.get_velocities(y.data(), u.data());
    yp = y, u[c] += h, sys.set_velocities(yp.data(), u.data());
    const Eigen::VectorXd gp = analytic_loads(sys, yp);
    yp = y, u[c] -= 2 * h, sys.set_velocities(yp.data(), u.data());
    Cfd.col(c) = (gp - analytic_loads(sys, yp)) / (2 * h);
  }
  Errors r;
  r.kmax = an.K.cwiseAbs().maxCoeff(), r.cmax = an.C.cwiseAbs().maxCoeff();
  r.k = (an.K - Kfd).cwiseAbs().maxCoeff() / r.kmax;
  r.c = r.cmax > 0 ? (an.C - Cfd).cwiseAbs().maxCoeff() / r.cmax : (an.C - Cfd).cwiseAbs().maxCoeff();
  return r;
}

// Tolerance of the element checks. The loads are smooth on the branch of
// the law they are on; a central difference of step h errs by h^2/6 |f'''|
// (truncation) plus about 1e-16 |f| / h (round-off). With h = 1e-5 and
// states of unit size (lengths, angles and rates ~1, so |f'''| ~ |f'| up to
// factors of a few) both are ~1e-10 to 1e-9 of the largest entry; 1e-7 leaves
// a margin of 100 over that, and is far below any error of an inexact
// derivative (a dropped term of the geometric stiffness or of J_l^-1 is
// ~1e-1 of the entries at these stretches and angles). Measured errors are
// printed.
constexpr double kStep = 1e-5, kTol = 1e-7;

// turn: an extra rotation (body axes) of the last body after the random
// state, for relative rotations near pi.
void check_scene(const char* name, const std::string& scene, double dr, double dth, const Vec3& turn = Vec3::Zero()) {
  auto m = test::compile_ok(scene);
  ASSERT_TRUE(m);
  System sys(*m);
  ASSERT_TRUE(sys.has_analytic_jacobians());
  for (unsigned seed : {1u, 2u, 3u}) {
    std::vector<double> y = random_state(sys, seed, dr, dth);
    std::vector<double> dq(sys.velocity_size(), 0.0);
    for (int i = 0; i < 3; ++i) dq[sys.velocity_size() - 3 + i] = turn[i];
    sys.displace(y.data(), dq.data(), 1.0);
    const Errors e = compare(sys, y, kStep);
    std::printf("%s seed %u: |K| %.3g error %.2e, |C| %.3g error %.2e\n", name, seed, e.kmax, e.k, e.cmax, e.c);
    EXPECT_GT(e.kmax, 0);
    EXPECT_LT(e.k, kTol) << name << " seed " << seed;
    EXPECT_LT(e.c, kTol) << name << " seed " << seed;
  }
}

}  // namespace

TEST(Jacobians, So3TangentMaps) {
  // J_r against differences of exp, J_l^-1 against differences of log, from
  // small angles through the series switch to near pi (central, h = 1e-6:
  // error ~h^2 ~1e-12, round-off ~1e-10).
  auto expm = [](const Vec3& v) { return Mat3(Eigen::AngleAxisd(v.norm(), v.norm() > 0 ? Vec3(v.normalized()) : Vec3::UnitX())); };
  auto logm = [](const Mat3& R) { return rotation_vector(Quat(R)); };
  const double h = 1e-6;
  for (double t : {1e-4, 5e-3, 0.02, 0.7, 2.0, 3.0}) {
    const Vec3 phi = t * Vec3(0.3, -0.5, 0.8).normalized();
    Mat3 Jr_fd, Jinv_fd;
    for (int c = 0; c < 3; ++c) {
      const Vec3 d = h * Vec3::Unit(c);
      // exp(phi)^T exp(phi + d) = exp(J_r d): its log over h.
      Jr_fd.col(c) = (logm(expm(phi).transpose() * expm(phi + d)) - logm(expm(phi).transpose() * expm(phi - d))) / (2 * h);
      Jinv_fd.col(c) = (logm(expm(d) * expm(phi)) - logm(expm(-d) * expm(phi))) / (2 * h);
    }
    const double er = (so3_right_jacobian(phi) - Jr_fd).norm(), el = (so3_left_jacobian_inverse(phi) - Jinv_fd).norm();
    std::printf("SO(3) |phi| %g: J_r error %.2e, J_l^-1 error %.2e\n", t, er, el);
    EXPECT_LT(er, 1e-8);
    EXPECT_LT(el, 1e-8);
  }
}

TEST(Jacobians, SpringDamperRigidBodies) {
  // Ends off the body origins (moment arms), bodies turned by tens of degrees;
  // random states stretch the spring by up to ~0.6 m of its 1.7 m (geometric
  // stiffness T/l large) and move everything.
  check_scene("spring_damper rigid-rigid", R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 2, "inertia": [1, 2, 3],
                  "orientation": { "euler_zyx_deg": [30, -20, 40] } },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 2], "position": [1.5, 0.3, -0.2],
                  "orientation": { "euler_zyx_deg": [-50, 25, 10] } } ],
    "forces": [ { "name": "s", "type": "spring_damper", "from": { "body": "a", "point": [0.3, -0.2, 0.1] },
                  "to": { "body": "b", "point": [-0.2, 0.4, 0.3] }, "stiffness": 1000, "damping": 30,
                  "free_length": 1.2 } ] })", 0.3, 0.5);
}

TEST(Jacobians, SpringDamperPointMassGroundAndGap) {
  // A point mass hung from the ground and from a rigid body by a
  // tension-only rope with free play (engaged: stretched beyond the gap).
  check_scene("spring_damper point mass / ground / gap", R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "p", "type": "point_mass", "mass": 3, "position": [0.4, 0.2, -2] },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 1, 2], "position": [1, 0, 0],
                  "orientation": { "euler_zyx_deg": [20, 35, -15] } } ],
    "forces": [ { "name": "s1", "type": "spring_damper", "from": [0, 0, 0], "to": { "body": "p" },
                  "stiffness": 500, "damping": 10, "free_length": 1.0 },
                { "name": "s2", "type": "spring_damper", "from": { "body": "b", "point": [0.2, 0.1, -0.3] },
                  "to": { "body": "p" }, "stiffness": 800, "damping": 5, "free_length": 1.0,
                  "acts": "tension", "gap": 0.05 } ] })", 0.2, 0.4);
}

TEST(Jacobians, SurrogateEveryInputAndLoadKind) {
  // A tanh network of nine inputs (a hinge's angle, scaled and shifted in t, and speed, the six pose
  // coordinates of a turned hull, an expression in t) whose three outputs
  // drive the hinge's torque, a force at a point of the hull (body axes), a
  // moment on the frame (body axes) and a force on the wheel (world axes):
  // the chain rule through the network, the inputs' derivatives and the turn
  // of each load's direction with its body.
  check_scene("surrogate", R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "frame", "type": "rigid", "mass": 2, "inertia": [1, 2, 3],
                  "orientation": { "euler_zyx_deg": [30, -20, 40] } },
                { "name": "wheel", "type": "rigid", "mass": 1, "inertia": [1, 1, 2], "position": [0.5, 0.2, 0.1],
                  "orientation": { "euler_zyx_deg": [-10, 15, 5] } },
                { "name": "hull", "type": "rigid", "mass": 3, "inertia": [2, 3, 4], "position": [0.3, -0.4, 0.2],
                  "orientation": { "euler_zyx_deg": [25, 10, -15] } } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "frame", "body2": "wheel", "at": [0.5, 0.2, 0.1],
                  "axis": [0.3, 1, 0.2] } ],
    "forces": [ { "name": "net", "type": "surrogate", "network": "tests/data/surrogate/jacobian_net.json",
                  "inputs": [ { "joint": "hinge", "quantity": "angle", "scale": -2.5, "plus": "0.2 + 0.5*t" }, { "joint": "hinge", "quantity": "speed" },
                              { "body": "hull", "quantity": "x" }, { "body": "hull", "quantity": "y" },
                              { "body": "hull", "quantity": "z" }, { "body": "hull", "quantity": "roll" },
                              { "body": "hull", "quantity": "pitch" }, { "body": "hull", "quantity": "yaw" },
                              { "expr": "0.3 + 0.1*t" } ],
                  "loads": [ { "output": "torque", "joint": "hinge", "load": "torque" },
                             { "output": "push", "body": "hull", "load": "force", "direction": [1, 0.5, -0.2],
                               "point": [0.4, -0.3, 0.2] },
                             { "output": "twist", "body": "frame", "load": "moment", "axis": [0.2, 1, 0.4], "factor": -0.7 },
                             { "output": "push", "body": "wheel", "load": "force", "direction": [0, 0.3, 1],
                               "point": [0.1, 0.2, -0.3], "frame": "world" } ] } ] })", 0.3, 0.4);
}

namespace {
// Two turned bodies joined by a bushing at a point off both origins;
// `extra` adds keys to the bushing.
std::string bushing_scene(const std::string& extra) {
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 1, "inertia": [1, 1, 1],
                  "orientation": { "euler_zyx_deg": [40, 10, -30] } },
                { "name": "b", "type": "rigid", "mass": 1, "inertia": [1, 2, 1], "position": [1, 0.5, 0],
                  "orientation": { "euler_zyx_deg": [-20, 30, 15] } } ],
    "forces": [ { "name": "k", "type": "bushing", "body1": "a", "body2": "b", "at": [0.6, 0.2, 0.3],
                  "stiffness": [100, 200, 300, 10, 20, 30], "damping": [1, 2, 3, 0.5, 0.2, 0.1])" + extra + " } ] }";
}
}  // namespace

TEST(Jacobians, BushingSixDof) {
  // Two turned bodies, a common point off both origins; random relative
  // rotations up to ~0.5 rad per axis (J_l^-1 far from the identity), a
  // dead band on two axes that the random states leave.
  check_scene("bushing", bushing_scene(R"(, "gap": [0.001, 0, 0, 0, 0.002, 0])"), 0.3, 0.5);
}

TEST(Jacobians, BushingNearHalfTurn) {
  // Relative rotations of 2.6-3.0 rad (J_l^-1's coefficient 1/t^2 - 1/(2 t
  // tan(t/2)) far from its small-angle value 1/12), short of pi, where the
  // rotation vector flips sign (the law jumps there: no derivative).
  check_scene("bushing near pi", bushing_scene(""), 0.1, 0.05, Vec3(1.0, 2.0, 1.5).normalized() * 2.8);
}

TEST(Jacobians, LineSdes) {
  // A line of 5 elements with shear, bending and torsion stiffness and SDE
  // damping, its elements turned by up to 0.3 rad each and moved by 0.05 m
  // (the axial stiffness is EA / l: stretches of 0.05 m give large tensions).
  check_scene("line SDEs", R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 5, "path": [[0, 0, 0], [3, 1, -1], [5, 2, -3]],
      "buoyancy": false,
      "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e5, "EI": [2e3, 3e3], "GJ": 1e3 },
      "damping": { "ratio": 0.05 } } ] })", 0.05, 0.3);
}

TEST(Jacobians, BeamElements) {
  // A curved beam of 5 corotational elements (issue 16) with unequal bending
  // stiffnesses, torsion and stiffness-proportional damping, its nodes moved
  // by up to 0.05 m and turned by up to 0.3 rad each (local rotations up to
  // ~0.6 rad, stretches of ~2 %), everything moving. The beam's blocks take
  // the geometric part by central differences inside the element (step 1e-5
  // of l0 and 1e-5 rad: ~1e-10 of the entries), well inside the tolerance.
  check_scene("beam elements", R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ { "name": "st", "type": "beam", "elements": 5, "path": [[0, 0, 0], [3, 1, -1], [5, 2, -3]],
      "buoyancy": false,
      "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e5, "EI": [2e3, 3e3], "GJ": 1e3 },
      "damping": { "time_constant": 0.01 } } ] })", 0.05, 0.3);
}

// The same with plastic bending (section.plasticity): the joints turned by
// up to 0.3 rad over 1.2 m elements bend the 4-inch pipe to ~6 kappa_y, so
// most fibres yield in the trial state from the (virgin) committed one; the
// bending rows must be the fibres' consistent tangent (Et here).
TEST(Jacobians, LinePlasticSdes) {
  check_scene("plastic line SDEs", R"({ "gravity": [0, 0, -9.81],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 5, "path": [[0, 0, 0], [3, 1, -1], [5, 2, -3]],
      "buoyancy": false,
      "section": { "outer_diameter": 0.1143, "wall_thickness": 0.0079, "youngs_modulus": 2.07e11, "density": 7850,
                   "plasticity": { "yield_stress": 4.5e8, "hardening_modulus": 2e9 } },
      "damping": { "ratio": 0.05 } } ] })", 0.05, 0.3);
}

namespace {
// A rigid body carrying a Morison cylinder off its origin (drag across and
// along the axis, added mass both ways), turned and, in the random states,
// moving at up to 1 m/s and 1 rad/s; `env` and `z` set the water and the
// body's height (the cylinder spans z - 1.2 ... z + 1.2 when upright).
std::string morison_scene(const std::string& env, double z, int segments) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "environment": { %s },
    "bodies": [ { "name": "b", "type": "rigid", "mass": 500, "inertia": [80, 90, 30], "position": [3, -2, %g],
                  "orientation": { "euler_zyx_deg": [30, 25, -10] } } ],
    "forces": [ { "name": "m", "type": "morison", "body": "b", "from": [0.2, -0.1, -1.0], "to": [0.1, 0.3, 1.4],
                  "diameter": 0.6, "cd_normal": 1.1, "cd_tangential": 0.3, "ca_normal": 0.9,
                  "ca_tangential": 0.2, "segments": %d } ] })JSON", env.c_str(), z, segments);
  return buf;
}
}  // namespace

TEST(Jacobians, MorisonSubmergedInCurrent) {
  // Wholly under water in a uniform current (relative velocities of every
  // direction, normal and tangential drag both active), analytic blocks.
  check_scene("morison submerged", morison_scene(R"("current": { "speed": 0.7, "direction_deg": 30 })", -20, 4), 0.3, 0.5);
}

TEST(Jacobians, MorisonInWaves) {
  // Under an Airy wave, 3 m above its trough: the water's velocity and
  // acceleration vary along the cylinder (their gradients, by differences,
  // enter the blocks), plus a sheared current.
  check_scene("morison in waves", morison_scene(R"("water": { "depth": 60 }, "waves": { "type": "airy", "height": 2,
    "period": 6, "direction_deg": 20 }, "current": { "profile": [[0, 1.0], [-30, 0.2]] })", -4, 3), 0.3, 0.5);
}

TEST(Jacobians, MorisonThroughTheSurface) {
  // Piercing the surface: the segments the surface cuts (wet length and
  // centroid moving with the body) go by the element's own differences.
  check_scene("morison at the surface", morison_scene(R"("water": { "depth": 60 }, "waves": { "type": "airy",
    "height": 1, "period": 7 })", 0.1, 5), 0.2, 0.2);
}

namespace {
// A turned rigid body on the seabed (z = -50) with three contact points off
// its origin, `pen` deep (the points at pen, pen + 0.1 mm and pen + 0.2 mm),
// friction ellipse along and across its axis.
std::string seabed_scene(double pen) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "depth": 50 },
      "seabed": { "stiffness": 2e5, "damping": 3000, "friction": { "axial": 0.3, "lateral": 0.6 } } },
    "bodies": [ { "name": "b", "type": "rigid", "mass": 100, "inertia": [5, 8, 9], "position": [1, 2, %.9g] } ],
    "forces": [ { "name": "bed", "type": "seabed", "body": "b", "length": 2, "axis": [0.8, 0.6, 0.2],
                  "points": [[-1, 0.2, -0.5], [0.5, -0.3, -0.5001], [1.2, 0.4, -0.5002]] } ] })JSON", -49.5 - pen);
  return buf;
}
}  // namespace

TEST(Jacobians, SeabedContactAndFriction) {
  // 5 cm deep (the linear spring), moving at up to 1 m/s: normal stiffness
  // and damping, friction sliding in every direction, the axis turning.
  check_scene("seabed", seabed_scene(0.05), 0.01, 0.01);
}

TEST(Jacobians, SeabedFirstContact) {
  // Within the first 0.1 mm (the C1 start of the spring, the damping fading
  // in), moved by no more than 1e-6 m so that no point leaves that range.
  check_scene("seabed at first contact", seabed_scene(2e-5), 1e-6, 1e-7);
}

namespace {
// A rigid box pressing at three points, 5 cm deep, on a plane fixed to a
// second rigid body (both turned, both moving: all four blocks of the pair),
// with the plane's x axis turned in it; `friction` and `extra` go into the
// contact. friction_velocity 0.5 m/s and stick_length 0.05 m keep the law
// off saturation at the random states (speeds ~1 m/s, moves ~2 cm).
std::string contact_scene(const char* friction, const char* extra = "") {
  const Mat3 R = euler_zyx_to_matrix(20 * M_PI / 180, 10 * M_PI / 180, -5 * M_PI / 180);
  const Vec3 a = Vec3(1, 2, 0.5) + R * Vec3(0, 0, 0.45);
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "deck", "type": "rigid", "mass": 50, "inertia": [4, 5, 6], "position": [1, 2, 0.5],
                  "orientation": { "euler_zyx_deg": [20, 10, -5] } },
                { "name": "a", "type": "rigid", "mass": 5, "inertia": [1, 2, 2], "position": [%.17g, %.17g, %.17g],
                  "orientation": { "euler_zyx_deg": [20, 10, -5] } } ],
    "forces": [ { "name": "c", "type": "contact", "body": "a", "points": [[0.5, 0.4, -0.5], [-0.5, 0.3, -0.5], [0.1, -0.4, -0.5]],
                  "surface": { "body": "deck", "point": [0, 0, 0], "normal": [0, 0, 1], "x_axis": [1, 1, 0.3] },
                  "stiffness": 1e4, "damping": 50, "friction": %s, "friction_velocity": 0.5, "stick_length": 0.05%s } ],
    "analysis": [ { "type": "static" } ] })JSON", a.x(), a.y(), a.z(), friction, extra);
  return buf;
}
}  // namespace

TEST(Jacobians, ContactFrictionIsotropicEllipticAndRail) {
  // The velocity law: the spring and damping on a turning, moving plane, the
  // scalar friction law and the elliptic one (and a rail: free along y).
  check_scene("contact isotropic", contact_scene("0.4"), 0.02, 0.02);
  check_scene("contact elliptic", contact_scene(R"({ "x": 0.5, "y": 0.2 })"), 0.02, 0.02);
  check_scene("contact rail", contact_scene(R"({ "x": 0.5, "y": 0 })"), 0.02, 0.02);
}

TEST(Jacobians, ContactStaticFriction) {
  // In a static stage with static_friction: the law on each point's
  // displacement from where it was when the stage began (System::begin_stage
  // at the initial state), the plane carrying the anchors with it.
  for (const char* friction : {"0.4", R"({ "x": 0.5, "y": 0.2 })"}) {
    auto m = test::compile_ok(contact_scene(friction, R"(, "static_friction": true)"));
    ASSERT_TRUE(m);
    System sys(*m);
    const std::vector<double> y0 = sys.initial_state();
    ASSERT_EQ(sys.begin_stage(m->stages.at(0), 0, y0.data()), "");
    for (unsigned seed : {1u, 2u, 3u}) {
      const std::vector<double> y = random_state(sys, seed, 0.02, 0.02);
      const Errors e = compare(sys, y, kStep);
      std::printf("contact static %s seed %u: |K| %.3g error %.2e, |C| %.3g error %.2e\n", friction, seed, e.kmax, e.k,
                  e.cmax, e.c);
      EXPECT_LT(e.k, kTol) << friction << " seed " << seed;
      EXPECT_LT(e.c, kTol) << friction << " seed " << seed;
    }
  }
}

namespace {

// A line of 20 elements from the seabed (resting part with contact and
// friction) up to a heaving top, Morison drag and added mass on every
// element: the SDEs, Morison and seabed are analytic (with "analytic" the joints and the inertia are differenced).
std::string touchdown_scene(const char* jac, const char* dynamic_jac = nullptr) {
  if (!dynamic_jac) dynamic_jac = jac;
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({
    "environment": { "water": { "depth": 100 },
      "seabed": { "stiffness": 1.1e5, "damping": 500, "friction": { "axial": 0.2, "lateral": 0.4 } } },
    "motions": { "top": { "type": "harmonic", "ramp": 1, "heave": [ { "amplitude": 0.5, "period": 4.0 } ] } },
    "bodies": [ { "name": "vessel", "type": "kinematic", "position": [90, 0, 0], "motion": "top" } ],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 20, "from": [0, 0, -100], "to": [90, 0, 0],
      "shape": "catenary", "length": 160, "seabed_contact": true,
      "section": { "mass_per_length": 30, "diameter": 0.1, "EA": 1e8, "EI": 1e4 },
      "hydro": { "cd_normal": 1.0, "ca_normal": 1.0 }, "damping": { "ratio": 0.02 },
      "ends": { "first": { "joint": "spherical" }, "last": { "joint": "spherical", "body": "vessel" } } } ],
    "analysis": [ { "type": "static", "jacobian": "%s" },
                  { "type": "dynamic", "t_end": 2,
                    "solver": { "type": "generalized_alpha", "dt": 0.01, "jacobian": "%s" } } ] })JSON", jac, dynamic_jac);
  return buf;
}

double max_position_difference(const Model& m, const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (const auto& body : m.bodies)
    if (body.dynamic())
      for (int i = 0; i < 3; ++i) d = std::max(d, std::abs(a[body.state_offset + i] - b[body.state_offset + i]));
  return d;
}

// The largest position difference between two runs of one model, over their outputs.
double run_difference(const Model& m, const test::RunOutcome& a, const test::RunOutcome& b) {
  EXPECT_EQ(a.rec.y.size(), b.rec.y.size());
  double d = 0;
  for (std::size_t k = 0; k < a.rec.y.size() && k < b.rec.y.size(); ++k)
    d = std::max(d, max_position_difference(m, a.rec.y[k], b.rec.y[k]));
  return d;
}

}  // namespace

TEST(Jacobians, StaticAnalyticMatchesFd) {
  auto ma = test::compile_ok(touchdown_scene("analytic")), mf = test::compile_ok(touchdown_scene("fd"));
  ASSERT_TRUE(ma && mf);
  System sa(*ma), sf(*mf);
  std::vector<double> ya = sa.initial_state(), yf = sf.initial_state();
  const StaticResult ra = test::solve_static(*ma, sa, ya), rf = test::solve_static(*mf, sf, yf);
  ASSERT_TRUE(ra.ok && rf.ok) << ra.message << rf.message;
  const double dx = max_position_difference(*ma, ya, yf);
  const double ca = double(ra.jacobian_evaluations) / ra.jacobians, cf = double(rf.jacobian_evaluations) / rf.jacobians;
  std::printf("static: analytic %d iterations, %ld matrices, %.1f evaluations each, residual %.1e N; fd %d, %ld, %.1f, "
              "residual %.1e N; positions differ by %.2e m\n", ra.iterations, ra.jacobians, ca, ra.force_residual,
              rf.iterations, rf.jacobians, cf, rf.force_residual, dx);
  // The iteration count is what the matrix changes: Newton with the exact
  // matrix converges quadratically, and so does fd's (its entries are right
  // to ~1e-7); an inexact term would make it linear and slower. Asserted:
  // no more iterations than fd.
  EXPECT_LE(ra.iterations, rf.iterations);
  // Both end at their final residuals r (printed); the softest stiffness of
  // the line is the suspended span's geometric stiffness, about T / L ~ 1e2
  // N/m, so the two equilibria differ by at most (r_a + r_f) / 1e2 m, and
  // by the round-off of positions (1e-13 of 160 m).
  EXPECT_LT(dx, (ra.force_residual + rf.force_residual) / 1e2 + 1e-11);
  // Differences of the joints' bodies alone need one colour (6 evaluations)
  // plus two at y; all by differences, neighbouring elements clash (>= 3 colours, 18).
  EXPECT_LT(ca, 10);
  EXPECT_GT(cf, 18);
}

namespace {
// Statics, then 2 s of generalized_alpha, as `offdyn run` does.
test::RunOutcome static_then_dynamic(const Model& m) {
  test::RunOutcome out;
  System sys(m);
  std::vector<double> y = sys.initial_state();
  EXPECT_TRUE(test::solve_static(m, sys, y).ok);
  out.rec.n = int(y.size());
  const Stage& st = m.stages.at(1);
  out.result = st.solver->integrate(sys, y, 0.0, st.t_end, 0.5, out.rec, out.stats);
  return out;
}
}  // namespace

TEST(Jacobians, GeneralizedAlphaElementsMatchesFd) {
  // `jacobian: "elements"` (the default): the matrix from every element's
  // blocks (SDEs, Morison, seabed analytic; the joints by their own
  // differences) and exact inertia terms, no residual differenced.
  auto me = test::compile_ok(touchdown_scene("analytic", "elements")), mf = test::compile_ok(touchdown_scene("fd"));
  ASSERT_TRUE(me && mf);
  const test::RunOutcome e = static_then_dynamic(*me), f = static_then_dynamic(*mf);
  ASSERT_TRUE(e.result.ok && f.result.ok) << e.result.message << f.result.message;
  ASSERT_EQ(e.rec.y.size(), f.rec.y.size());
  const double dx = run_difference(*me, e, f);
  std::printf("generalized_alpha: elements %ld evaluations, %ld matrices, %ld for them; fd %ld, %ld, %ld; positions "
              "differ by %.2e m\n", e.stats.rhs_evaluations, e.stats.jacobians, e.stats.jacobian_evaluations,
              f.stats.rhs_evaluations, f.stats.jacobians, f.stats.jacobian_evaluations, dx);
  // As GeneralizedAlphaAnalyticMatchesFd below: Newton's tolerance, beta h^2 per step.
  EXPECT_LT(dx, 1e-7);
  // Newton residuals (evaluations less those spent on matrices): an exact
  // matrix needs no more iterations than fd's (5 % for the different refresh points).
  const long ne = e.stats.rhs_evaluations - e.stats.jacobian_evaluations;
  const long nf = f.stats.rhs_evaluations - f.stats.jacobian_evaluations;
  std::printf("generalized_alpha: Newton residuals elements %ld, fd %ld\n", ne, nf);
  EXPECT_LE(ne, nf * 105 / 100);
  EXPECT_EQ(e.stats.jacobian_evaluations, 0);
  EXPECT_GT(e.stats.jacobians, 0);
  EXPECT_LT(e.stats.rhs_evaluations, f.stats.rhs_evaluations);
}

TEST(Jacobians, GeneralizedAlphaAnalyticMatchesFd) {
  auto ma = test::compile_ok(touchdown_scene("analytic")), mf = test::compile_ok(touchdown_scene("fd"));
  ASSERT_TRUE(ma && mf);
  const test::RunOutcome a = static_then_dynamic(*ma), f = static_then_dynamic(*mf);
  ASSERT_TRUE(a.result.ok && f.result.ok) << a.result.message << f.result.message;
  ASSERT_EQ(a.rec.y.size(), f.rec.y.size());
  const double dx = run_difference(*ma, a, f);
  const double ca = double(a.stats.jacobian_evaluations) / a.stats.jacobians;
  const double cf = double(f.stats.jacobian_evaluations) / f.stats.jacobians;
  std::printf("generalized_alpha: analytic %ld evaluations, %ld matrices, %.1f evaluations each; fd %ld, %ld, %.1f; "
              "positions differ by %.2e m\n", a.stats.rhs_evaluations, a.stats.jacobians, ca, f.stats.rhs_evaluations,
              f.stats.jacobians, cf, dx);
  // Each step's Newton stops when the accelerations' last change is below
  // 1e-6 (1 + max |a|): positions to beta h^2 of that (beta = 0.309 for
  // rho_inf 0.8, h = 0.01), 3.4e-10 m per step with |a| <= 10 m/s^2; over
  // 200 steps the two runs (different iteration matrices, so different last
  // iterates) may drift apart by 6.8e-8 m: asserted 1e-7 m.
  EXPECT_LT(dx, 1e-7);
  const long na = a.stats.rhs_evaluations - a.stats.jacobian_evaluations;
  const long nf = f.stats.rhs_evaluations - f.stats.jacobian_evaluations;
  std::printf("generalized_alpha: Newton residuals analytic %ld, fd %ld\n", na, nf);
  EXPECT_LE(na, nf * 105 / 100);
  EXPECT_LT(ca, cf);
  EXPECT_LT(ca, 10);
}


TEST(Jacobians, GeneralizedAlphaSpinningBushingChain) {
  // Three rigid bodies in a chain of bushings, hung from the ground by a
  // spring-damper, spinning at 3 rad/s and swinging: rotation increments
  // h omega of 0.03 rad per step, where the tangent map T(h x) of the
  // iteration matrix matters. With the bushings and the spring analytic,
  // only the inertia terms are differenced: one colour.
  auto scene = [](const char* jac) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, -9.81],
      "bodies": [ { "name": "a", "type": "rigid", "mass": 2, "inertia": [0.2, 0.3, 0.4], "position": [0, 0, -1],
                    "angular_velocity": [0, 0, 3], "orientation": { "euler_zyx_deg": [10, 20, 0] } },
                  { "name": "b", "type": "rigid", "mass": 1, "inertia": [0.1, 0.2, 0.2], "position": [1, 0, -1],
                    "angular_velocity": [1, 0, 3] },
                  { "name": "c", "type": "rigid", "mass": 1, "inertia": [0.1, 0.1, 0.2], "position": [2, 0, -1],
                    "velocity": [0, 1, 0] } ],
      "forces": [ { "name": "s", "type": "spring_damper", "from": [0, 0, 0], "to": { "body": "a", "point": [0.1, 0, 0.2] },
                    "stiffness": 2000, "damping": 5 },
                  { "name": "k1", "type": "bushing", "body1": "a", "body2": "b", "at": [0.5, 0, -1],
                    "stiffness": [5e4, 5e4, 5e4, 500, 800, 800], "damping": [10, 10, 10, 1, 1, 1] },
                  { "name": "k2", "type": "bushing", "body1": "b", "body2": "c", "at": [1.5, 0, -1],
                    "stiffness": [5e4, 5e4, 5e4, 500, 800, 800], "damping": [10, 10, 10, 1, 1, 1] } ],
      "analysis": [ { "type": "dynamic", "t_end": 1,
                      "solver": { "type": "generalized_alpha", "dt": 0.01, "jacobian": "%s" } } ] })JSON", jac);
    return std::string(buf);
  };
  auto ma = test::compile_ok(scene("analytic")), mf = test::compile_ok(scene("fd"));
  ASSERT_TRUE(ma && mf);
  const test::RunOutcome a = test::integrate(*ma, 0.1), f = test::integrate(*mf, 0.1);
  ASSERT_TRUE(a.result.ok && f.result.ok) << a.result.message << f.result.message;
  const double dx = run_difference(*ma, a, f);
  std::printf("spinning chain: analytic %ld evaluations, %ld matrices, %ld for them; fd %ld, %ld, %ld; "
              "positions differ by %.2e m\n", a.stats.rhs_evaluations, a.stats.jacobians, a.stats.jacobian_evaluations,
              f.stats.rhs_evaluations, f.stats.jacobians, f.stats.jacobian_evaluations, dx);
  // Newton tolerance 1e-6 (1 + max |a|) on the accelerations, beta h^2 of
  // that in the positions per step (beta 0.309, h 0.01; |a| <= omega^2 r +
  // g ~ 20 m/s^2): 6.5e-10 m per step, 6.5e-8 m over 100 steps: asserted 1e-7.
  EXPECT_LT(dx, 1e-7);
  const long na = a.stats.rhs_evaluations - a.stats.jacobian_evaluations;
  const long nf = f.stats.rhs_evaluations - f.stats.jacobian_evaluations;
  std::printf("spinning chain: Newton residuals analytic %ld, fd %ld\n", na, nf);
  EXPECT_LE(na, nf * 105 / 100);
  EXPECT_EQ(a.stats.jacobian_evaluations, 7 * a.stats.jacobians);  // one colour, 6 + the iterate
  EXPECT_EQ(f.stats.jacobian_evaluations, 19 * f.stats.jacobians);  // three colours
  // An exact matrix needs no more refreshes than the differenced one.
  EXPECT_LE(a.stats.jacobians, f.stats.jacobians);
  // `jacobian: "elements"`: the inertia blocks built, no residual
  // differenced; the same motion. (The gyroscopic part of those blocks is
  // ~2 % of them at this spin: leaving it out changes little here, 484
  // instead of 482 evaluations, so this does not check it.)
  auto me = test::compile_ok(scene("elements"));
  ASSERT_TRUE(me);
  const test::RunOutcome e = test::integrate(*me, 0.1);
  ASSERT_TRUE(e.result.ok) << e.result.message;
  const double de = run_difference(*me, e, f);
  std::printf("spinning chain: elements %ld evaluations, %ld matrices, %ld for them; positions differ from fd by %.2e m\n",
              e.stats.rhs_evaluations, e.stats.jacobians, e.stats.jacobian_evaluations, de);
  EXPECT_LT(de, 1e-7);
  EXPECT_EQ(e.stats.jacobian_evaluations, 0);
  std::printf("spinning chain: Newton residuals elements %ld\n", e.stats.rhs_evaluations);
  EXPECT_LE(e.stats.rhs_evaluations, nf * 105 / 100);
  // (Its matrices are cheap, so it rebuilds a stale one sooner: more of them.)
  EXPECT_LT(e.stats.rhs_evaluations, f.stats.rhs_evaluations);
}

namespace {
// Every load of the model in velocity coordinates with the joints' reactions
// for fixed multipliers: f(q, u) - G(q)^T lambda, as the implicit solvers'
// force rows have it.
Eigen::VectorXd loads_with_reactions(System& sys, const std::vector<double>& y, const Eigen::VectorXd& lambda) {
  const int nu = sys.velocity_size();
  Eigen::VectorXd f(nu), gt(nu);
  sys.static_forces(0, y.data(), f.data());
  ConstraintSolver* cs = sys.constraint_solver();
  cs->evaluate(EvalContext(0, sys.workspace().kin.data()));
  cs->transpose_times(lambda.data(), gt.data());
  return f - gt;
}
}  // namespace

TEST(Jacobians, AllBlocksWithJointsAndDifferencedElements) {
  // System::load_all_jacobians (generalized_alpha's `jacobian: "elements"`):
  // a hinged rigid body pressing on the ground plane at two points (contact
  // with friction, analytic since contact has its Jacobian),
  // a second body on a ball joint to it, a point mass hung from it by a rope
  // over a point of the second body (three bodies in one element) and a
  // spring-damper (analytic), at random states with random multipliers,
  // against central differences of all loads and reactions f - G^T lambda.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "a", "type": "rigid", "mass": 5, "inertia": [1, 2, 2], "position": [1, 0, 0.3],
                  "orientation": { "euler_zyx_deg": [20, 10, -5] } },
                { "name": "b", "type": "rigid", "mass": 2, "inertia": [0.3, 0.4, 0.5], "position": [2, 0.5, 1],
                  "orientation": { "euler_zyx_deg": [-30, 15, 40] } },
                { "name": "p", "type": "point_mass", "mass": 1, "position": [2.5, 0.2, -1] } ],
    "joints": [ { "name": "hinge", "type": "revolute", "body1": "ground", "body2": "a", "at": [0, 0, 0.3], "axis": [0, 1, 0] },
                { "name": "ball", "type": "spherical", "body1": "a", "body2": "b", "at": [2, 0, 0.6] } ],
    "forces": [ { "name": "c", "type": "contact", "body": "a", "points": [[0.5, 0.2, -0.35], [-0.4, -0.1, -0.33]],
                  "surface": { "body": "ground" }, "stiffness": 1e4, "damping": 50, "friction": 0.4,
                  "friction_velocity": 0.1 },
                { "name": "r", "type": "rope", "path": [[0, 0, 3], { "body": "b", "point": [0.2, 0, 0.3] }, { "body": "p" }],
                  "EA": 5e3, "damping": 20, "length": 4 },
                { "name": "s", "type": "spring_damper", "from": { "body": "a", "point": [0.3, 0, 0] },
                  "to": { "body": "b", "point": [0, 0.2, 0] }, "stiffness": 300, "damping": 4 } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  const int nu = sys.velocity_size(), nc = sys.constraint_solver()->rows();
  for (unsigned seed : {1u, 2u, 3u}) {
    std::vector<double> y = random_state(sys, seed, 0.02, 0.05);
    std::mt19937 gen(seed + 10);
    std::uniform_real_distribution<double> U(-100, 100);
    Eigen::VectorXd lambda(nc);
    for (int k = 0; k < nc; ++k) lambda[k] = U(gen);
    DenseSink an(sys);
    sys.load_all_jacobians(0, y.data(), lambda.data(), an);
    Eigen::MatrixXd Kfd(nu, nu), Cfd(nu, nu);
    std::vector<double> e(nu, 0.0), yp, u(nu);
    for (int c = 0; c < nu; ++c) {
      e[c] = kStep;
      yp = y, sys.displace(yp.data(), e.data(), 1.0);
      const Eigen::VectorXd fp = loads_with_reactions(sys, yp, lambda);
      yp = y, sys.displace(yp.data(), e.data(), -1.0);
      Kfd.col(c) = (fp - loads_with_reactions(sys, yp, lambda)) / (2 * kStep);
      e[c] = 0;
      sys.get_velocities(y.data(), u.data());
      yp = y, u[c] += kStep, sys.set_velocities(yp.data(), u.data());
      const Eigen::VectorXd gp = loads_with_reactions(sys, yp, lambda);
      yp = y, u[c] -= 2 * kStep, sys.set_velocities(yp.data(), u.data());
      Cfd.col(c) = (gp - loads_with_reactions(sys, yp, lambda)) / (2 * kStep);
    }
    const double ek = (an.K - Kfd).cwiseAbs().maxCoeff() / an.K.cwiseAbs().maxCoeff();
    const double ec = (an.C - Cfd).cwiseAbs().maxCoeff() / an.C.cwiseAbs().maxCoeff();
    std::printf("all blocks seed %u: |K| %.3g error %.2e, |C| %.3g error %.2e\n", seed, an.K.cwiseAbs().maxCoeff(), ek,
                an.C.cwiseAbs().maxCoeff(), ec);
    // The rope and the joints go by LocalDifferences' forward
    // differences (steps 1e-8 of the size for translations, 1e-7 for the
    // rest): truncation ~1e-7 of the entries at these unit-size states,
    // round-off ~1e-8; 1e-5 leaves a margin of 100 and is far below what a
    // missing term makes (the joints' geometric stiffness lambda x arm is
    // ~1e-1 of the entries here).
    EXPECT_LT(ek, 1e-5) << "seed " << seed;
    EXPECT_LT(ec, 1e-5) << "seed " << seed;
  }
}

TEST(Jacobians, GeneralizedAlphaElementsMatrixOnASpinningTop) {
  // A heavy top spinning at 40 rad/s on a ball joint at the ground, tilted
  // 30 degrees: the gyroscopic part of the inertia blocks (cv |w| I against
  // ca I, ~1/4 here), the joint's rows G T / (beta h) and its reaction's
  // stiffness (m g times the 0.5 m arm) all matter in the iteration matrix.
  // With a tight tolerance each inexact part would slow Newton from
  // quadratic to linear convergence, so the Newton residuals (evaluations
  // less those spent on matrices) with `elements` must not exceed those
  // with `fd` by more than a few per cent. (Tried: without the gyroscopic
  // term they are 75 % more, without the joint's reaction stiffness 22 %
  // more; without the rotation part of the constraint rows the run fails.)
  auto scene = [](const char* jac) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, -9.81],
      "bodies": [ { "name": "top", "type": "rigid", "mass": 2, "inertia": [0.12, 0.12, 0.03],
                    "position": [0.25, 0, 0.4330127018922193], "orientation": { "euler_zyx_deg": [0, 30, 0] },
                    "angular_velocity": [0, 0, 40] } ],
      "joints": [ { "name": "tip", "type": "spherical", "body1": "ground", "body2": "top", "at": [0, 0, 0] } ],
      "analysis": [ { "type": "dynamic", "t_end": 1,
                      "solver": { "type": "generalized_alpha", "dt": 0.005, "newton_tolerance": 1e-10,
                                  "jacobian": "%s" } } ] })JSON", jac);
    return std::string(buf);
  };
  auto me = test::compile_ok(scene("elements")), mf = test::compile_ok(scene("fd"));
  ASSERT_TRUE(me && mf);
  const test::RunOutcome e = test::integrate(*me, 0.05), f = test::integrate(*mf, 0.05);
  ASSERT_TRUE(e.result.ok && f.result.ok) << e.result.message << f.result.message;
  const double dx = run_difference(*me, e, f);
  const long ne = e.stats.rhs_evaluations - e.stats.jacobian_evaluations;
  const long nf = f.stats.rhs_evaluations - f.stats.jacobian_evaluations;
  std::printf("spinning top: Newton residuals elements %ld (%ld matrices), fd %ld (%ld matrices); positions differ by %.2e m\n",
              ne, e.stats.jacobians, nf, f.stats.jacobians, dx);
  EXPECT_LT(dx, 1e-6);  // Newton tolerance 1e-10: the runs agree far closer
  EXPECT_LE(ne, nf * 105 / 100);
}

TEST(Jacobians, RollerOnALine) {
  // A roller on a turned, moving rigid frame (axis askew to the pipe),
  // pressing 3 cm into the middle element of a 3-element line: the nearest
  // point moving along the element, the normal turning with both, the
  // damping on the relative velocity at the contact and the friction along
  // the pipe (friction_velocity 2 m/s keeps tanh off saturation at speeds
  // ~1 m/s). Moves of 5 mm keep the contact on the same element.
  const double reach = 0.1 + 0.05;
  check_scene("roller", R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "frame", "type": "rigid", "mass": 50, "inertia": [4, 5, 6], "position": [1.5, 0.1, -0.5],
                  "orientation": { "euler_zyx_deg": [20, 10, -5] } } ],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 3, "from": [0, 0, 0], "to": [3, 0, 0.3],
      "buoyancy": false, "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e5, "EI": 2e3, "GJ": 1e3 } } ],
    "forces": [ { "name": "r", "type": "roller", "body": "frame", "at": [1.5, 0.05, )" + std::to_string(0.15 - reach + 0.03) +
                  R"(], "axis": [0.2, 1, 0.1], "radius": 0.1, "line": "pipe", "stiffness": 1e4, "damping": 50,
                  "friction": 0.4, "friction_velocity": 2 } ] })",
              0.005, 0.005);
}

TEST(Jacobians, RollerOverAnElementJoint) {
  // The roller right under the joint of the first two elements: the load is
  // blended over both elements (weights from their penetrations, which are
  // within the blending width 1e-4 reach of each other there), so the
  // blocks couple both elements with the frame. The states stay within the
  // blend (moves of 1e-7), and so do central differences of step 1e-8;
  // their round-off is ~1e-16 |f| / h = 1e-8 of the entries, so the bound
  // is 1e-6 here.
  auto m = test::compile_ok(R"({ "gravity": [0, 0, -9.81],
    "bodies": [ { "name": "frame", "type": "rigid", "mass": 50, "inertia": [4, 5, 6], "position": [1, 0.1, -0.5],
                  "orientation": { "euler_zyx_deg": [20, 10, -5] } } ],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 3, "from": [0, 0, 0], "to": [3, 0, 0.3],
      "buoyancy": false, "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e5, "EI": 2e3, "GJ": 1e3 } } ],
    "forces": [ { "name": "r", "type": "roller", "body": "frame", "at": [1, 0, -0.92], "axis": [0, 1, 0],
                  "radius": 1.0, "line": "pipe", "stiffness": 1e4, "damping": 50,
                  "friction": 0.4, "friction_velocity": 2 } ] })");
  ASSERT_TRUE(m);
  System sys(*m);
  for (unsigned seed : {1u, 2u}) {
    std::vector<double> y = random_state(sys, seed, 1e-7, 1e-7);
    const Errors e = compare(sys, y, 1e-8);
    std::printf("roller at a joint seed %u: |K| %.3g error %.2e, |C| %.3g error %.2e\n", seed, e.kmax, e.k, e.cmax, e.c);
    EXPECT_LT(e.k, 1e-6);
    EXPECT_LT(e.c, 1e-6);
  }
}
