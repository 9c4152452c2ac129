// Lines of rigid finite elements (VERIFICATION.md V6, V5 for a line) and the
// J-lay statics of seed Tables 9.4 and 9.5.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

using test::solve_static;

// Force on the line at its last end from the support (world), after statics.
Vec3 end_reaction(const std::string& scene, const std::string& end = "pipe.end_last") {
  auto m = test::compile_ok(scene);
  if (!m) return Vec3::Constant(NAN);
  System sys(*m);
  auto y = sys.initial_state();
  const StaticResult r = solve_static(*m, sys, y);
  EXPECT_TRUE(r.ok) << r.message;
  return Vec3(test::channel_value(sys, end + ".reaction", 0, y).data());
}

// Newton's method on two equations from p, with a forward-difference
// Jacobian (relative step 1e-7), until the step is 1e-12 of p.
template <class F>
Eigen::Vector2d newton2(const F& eqs, Eigen::Vector2d p) {
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d f = eqs(p);
    Eigen::Matrix2d J;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d q = p;
      q[j] *= 1 + 1e-7;
      J.col(j) = (eqs(q) - f) / (p[j] * 1e-7);
    }
    const Eigen::Vector2d dp = J.fullPivLu().solve(-f);
    p += dp;
    if (dp.norm() < 1e-12 * p.norm()) break;
  }
  return p;
}

// Elastic catenary between (0, 0) and (X, h), h > 0, length L, weight w, EA:
// the force (H, V) at the upper end from V6, by Newton on the two equations.
Eigen::Vector2d catenary_end_force(double X, double h, double L, double w, double EA) {
  auto eqs = [&](const Eigen::Vector2d& p) {
    const double H = p[0], V = p[1];
    return Eigen::Vector2d(H / w * (std::asinh(V / H) - std::asinh((V - w * L) / H)) + H * L / EA - X,
                           H / w * (std::sqrt(1 + V * V / (H * H)) - std::sqrt(1 + (V - w * L) * (V - w * L) / (H * H))) +
                               (V * L - w * L * L / 2) / EA - h);
  };
  // A rough start; the root is checked below.
  const Eigen::Vector2d p = newton2(eqs, Eigen::Vector2d(0.3 * w * L, 0.6 * w * L));
  EXPECT_LT(eqs(p).norm(), 1e-9 * L);
  return p;
}

std::string suspended_scene(int N) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, -10],
    "assemblies": [ { "name": "pipe", "type": "line", "elements": %d, "from": [0, 0, 100], "to": [80, 0, 120],
      "shape": "catenary", "length": 100,
      "section": { "mass_per_length": 10, "diameter": 0.05, "EA": 1e7, "EI": 1e-3 },
      "ends": { "first": { "joint": "spherical" }, "last": { "joint": "spherical" } } } ],
    "analysis": [ { "type": "static" } ] })JSON", N);
  return buf;
}

}  // namespace

TEST(V6_Catenary, SuspendedEndForcesConvergeInN) {
  // 100 m of 10 kg/m (w = 100 N/m) between (0, 100) and (80, 120) in air,
  // EA = 1e7 N, no bending. The RFE line is a chain of N links with its mass
  // at the link centres: the end force converges as 1/N^2.
  const Eigen::Vector2d ref = catenary_end_force(80, 20, 100, 100, 1e7);
  double prev = 0;
  for (int N : {5, 10, 20, 40}) {
    const Vec3 R = end_reaction(suspended_scene(N));
    const double err = std::hypot(R.x() - ref[0], R.z() - ref[1]) / ref.norm();
    std::printf("V6 suspended N %d: H %.3f V %.3f (exact %.3f %.3f) relative error %.2e\n", N, R.x(), R.z(), ref[0],
                ref[1], err);
    if (prev > 0) {
      EXPECT_GT(prev / err, 3.0) << "1/N^2: about 4x per doubling";
    }
    prev = err;
  }
  EXPECT_LT(prev, 2e-4);
}

TEST(V6_Catenary, TouchdownOnAFlatSeabed) {
  // 1000 m of line, w = 100 N/m submerged, from a point on the seabed (600 m
  // deep) to (700, 0, 0); a frictionless seabed of the J-lay's stiffness
  // (1.1e5 N/m^2, sinking 0.9 mm): the V6
  // touchdown formulas give H and V at the top. The touchdown point is only
  // resolved to an element length l: the error is first order in l/L, and not
  // monotonic (it depends on where the touchdown falls between two nodes);
  // asserted: below 0.02 l/L (measured 1.4e-4, 3.8e-4, 1.3e-5 for N = 25, 50, 100).
  const double w = 100, EA = 1e8, L = 1000, X = 700, h = 600;
  // Solve x = L - V/w + (H/w) asinh(V/H) + H L/EA, z = (H/w)(sqrt(1 + (V/H)^2) - 1) + V^2/(2 EA w).
  auto eqs = [&](const Eigen::Vector2d& q) {
    const double H = q[0], V = q[1];
    return Eigen::Vector2d(L - V / w + H / w * std::asinh(V / H) + H * L / EA - X,
                           H / w * (std::sqrt(1 + V * V / (H * H)) - 1) + V * V / (2 * EA * w) - h);
  };
  const Eigen::Vector2d p = newton2(eqs, Eigen::Vector2d(20000, 60000));
  ASSERT_LT(eqs(p).norm(), 1e-6);
  for (int N : {25, 50, 100}) {
    // mass 1025 * A + w/g per metre with D = 0.1: the submerged weight is w.
    const double A = M_PI * 0.01 / 4, mpl = 1025 * A + w / 9.81;
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"JSON({ "environment": { "water": { "depth": 600 }, "seabed": { "stiffness": 1.1e5 } },
      "assemblies": [ { "name": "pipe", "type": "line", "elements": %d, "from": [0, 0, -600], "to": [700, 0, 0],
        "shape": "catenary", "length": 1000, "seabed_contact": true,
        "section": { "mass_per_length": %.17g, "diameter": 0.1, "EA": 1e8, "EI": 1e-3 },
        "ends": { "first": { "joint": "spherical" }, "last": { "joint": "spherical" } } } ],
      "analysis": [ { "type": "static" } ] })JSON", N, mpl);
    const Vec3 R = end_reaction(buf);
    const double err = std::hypot(R.x() - p[0], R.z() - p[1]) / p.norm();
    std::printf("V6 touchdown N %d: H %.2f V %.2f (exact %.2f %.2f) relative error %.2e\n", N, R.x(), R.z(), p[0], p[1], err);
    EXPECT_LT(err, 0.02 / N) << N;
  }
}

TEST(V5_LineCantilever, TipDeflectionConverges) {
  // A clamped 10 m line (EI = 1e6 N m^2, no gravity) with 10 N at its tip:
  // P L^3 / (3 EI) = 3.333e-3 m (small: linear theory holds to 1e-7). With N equal elements the N - 1 joint springs
  // miss half an element of flexibility at the clamp: error ~ 3/(2N), halving
  // per doubling of N.
  const double exact = 10.0 * 1000 / (3 * 1e6);
  double prev = 0;
  for (int N : {10, 20, 40}) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"JSON({ "gravity": [0, 0, 0],
      "assemblies": [ { "name": "pipe", "type": "line", "elements": %d, "from": [0, 0, 0], "to": [10, 0, 0],
        "section": { "mass_per_length": 100, "diameter": 0.2, "EA": 1e9, "EI": 1e6 },
        "ends": { "first": { "joint": "fixed" } } } ],
      "forces": [ { "name": "P", "type": "external", "body": "pipe.last", "point": [%.17g, 0, 0], "force": [0, 0, -10] } ],
      "analysis": [ { "type": "static" } ] })JSON", N, 5.0 / N);
    auto m = test::compile_ok(buf);
    System sys(*m);
    auto y = sys.initial_state();
    const StaticResult r = solve_static(*m, sys, y);
    ASSERT_TRUE(r.ok) << r.message;
    const BodyDef& tip = m->bodies.back();
    const double* s = y.data() + tip.state_offset;
    const Vec3 x = Vec3(s[0], s[1], s[2]) + Quat(s[3], s[4], s[5], s[6]).toRotationMatrix() * Vec3(5.0 / N, 0, 0);
    const double err = std::abs(-x.z() - exact) / exact;
    std::printf("V5 line cantilever N %d: deflection %.6e m (exact %.6e) relative error %.3e\n", N, -x.z(), exact, err);
    EXPECT_NEAR(err, 1.5 / N, 0.3 / N);
    if (prev > 0) {
      EXPECT_NEAR(prev / err, 2.0, 0.3);
    }
    prev = err;
  }
}

TEST(Lines, BadLinesAreReported) {
  const std::string e = test::compile_errors(R"({ "assemblies": [
    { "name": "a", "type": "line", "elements": 4, "from": [0, 0, 0],
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e6, "outer_diameter": 0.1 } },
    { "name": "b", "type": "line", "elements": 4, "from": [0, 0, 0], "to": [1, 0, 0], "seabed_contact": true,
      "section": { "outer_diameter": 0.1, "wall_thickness": 0.06, "youngs_modulus": 2e11, "density": 7850 } } ] })");
  EXPECT_NE(e.find("/assemblies/0/section: give pipe geometry or direct properties, not both"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/1/section/wall_thickness: the wall is thicker than the radius"), std::string::npos) << e;
}

// ---- J-lay statics: seed Tables 9.4 and 9.5 -----------------------------------

TEST(JLay, ForcesAtSMatchTheSeedProgramWithinOnePointFivePercent) {
  // The reconstruction of seed/ERRATA.md. Reference: the seed's own program
  // (PipeLaySim column), except R12-SN-L750 V_S whose printed 1032.1 kN is a
  // misprint (ERRATA: about 1132); there the ANSYS column (1129.3) is used.
  struct Row { const char* name; double px, py; };
  const Row rows[] = {{"R4-SP-L700", 19.58, 48.38},    {"R4-SP-L725", 24.86, 51.89},
                      {"R4-SP-L750", 32.15, 56.24},    {"R4-SN-L700", 48.99, 122.06},
                      {"R4-SN-L725", 62.49, 130.0},    {"R4-SN-L750", 80.78, 141.2},
                      {"R12-SP-L700", 128.7, 320.0},   {"R12-SP-L725", 165.1, 343.1},
                      {"R12-SP-L750", 213.8, 371.5},   {"R12-SN-L700", 393.4, 967.87},
                      {"R12-SN-L725", 501.7, 1040.2},  {"R12-SN-L750", 648.78, 1129.3}};
  std::ifstream in(std::string(OFFDYN_SOURCE_DIR) + "/models/jlay/jlay.json");
  std::stringstream text;
  text << in.rdbuf();
  for (const Row& row : rows) {
    Diagnostics diag;
    auto m = test::compile(text.str(), diag, row.name);
    ASSERT_TRUE(m) << diag.format("jlay.json", SourceMap::build(text.str()));
    System sys(*m);
    auto y = sys.initial_state();
    const StaticResult r = solve_static(*m, sys, y);
    ASSERT_TRUE(r.ok) << row.name << ": " << r.message;
    const auto S = test::channel_value(sys, "pipe.end_last.reaction", 0, y);
    const double ex = S[0] / 1e3 / row.px - 1, ez = S[2] / 1e3 / row.py - 1;
    std::printf("J-lay %-12s P_X(S) %8.2f kN (seed %8.2f, %+.2f %%)  P_Y(S) %8.2f kN (seed %8.2f, %+.2f %%)\n", row.name,
                S[0] / 1e3, row.px, 100 * ex, S[2] / 1e3, row.py, 100 * ez);
    EXPECT_LT(std::abs(ex), 0.015) << row.name;
    EXPECT_LT(std::abs(ez), 0.015) << row.name;
  }
}

TEST(Lines, PipeStressFromWallTensionBendingAndPressure) {
  // A 20 m empty steel pipe hanging straight down from z = -100 m in two
  // elements: at the middle joint (z = -110 m) the effective tension is the
  // submerged weight of the 10 m below; with the external pressure the wall
  // tension is T_eff + p_e A_e, the hoop stress -p_e D / (2 t), and the HMH
  // stress sqrt(sa^2 + sh^2 - sa sh) (no bending, no torsion).
  const double D = 0.2, t = 0.01, Di = D - 2 * t, rho = 1025, g = 9.81;
  const double As = M_PI / 4 * (D * D - Di * Di), Ae = M_PI / 4 * D * D;
  auto m = test::compile_ok(R"({ "environment": { "water": { "depth": 500 } },
    "assemblies": [ { "name": "pipe", "type": "line", "elements": 2, "from": [0, 0, -100], "to": [0, 0, -120],
      "section": { "outer_diameter": 0.2, "wall_thickness": 0.01, "youngs_modulus": 2e11, "density": 7850 },
      "ends": { "first": { "joint": "spherical" } } } ],
    "analysis": [ { "type": "static" } ] })");
  System sys(*m);
  auto y = sys.initial_state();
  ASSERT_TRUE(solve_static(*m, sys, y).ok);
  // The static residual is 1e-6 of the weight; the stretch (1e-5 m) moves the node negligibly.
  const double T = (7850 * As - rho * Ae) * g * 10;
  EXPECT_NEAR(test::channel_value(sys, "pipe.tension", 0, y)[0], T, 1e-5 * T);
  const double pe = rho * g * 110, sa = (T + pe * Ae) / As, sh = -pe * D / (2 * t);
  const double vm = std::sqrt(sa * sa + sh * sh - sa * sh);
  EXPECT_NEAR(test::channel_value(sys, "pipe.von_mises", 0, y)[0], vm, 1e-5 * vm);
}

TEST(Lines, AbsurdSizesAreRefusedNotAllocated) {
  // A typo of a few zeros must be an error, not a billion bodies.
  const std::string e = test::compile_errors(R"({ "assemblies": [
    { "name": "a", "type": "line", "elements": 1000000000, "from": [0, 0, 0], "to": [1, 0, 0],
      "section": { "mass_per_length": 1, "diameter": 0.1, "EA": 1e6 } } ] })");
  EXPECT_NE(e.find("/assemblies/0/elements: value out of range"), std::string::npos) << e;
}

TEST(Lines, ImpossibleCatenaryStartsAreErrors) {
  // 1500 m from the seabed at 600 m depth to a point 700 m away: more line
  // than span plus drop; and a hanging catenary that would cut the seabed.
  const std::string e = test::compile_errors(R"({ "environment": { "water": { "depth": 600 }, "seabed": { "stiffness": 1e5 } },
    "assemblies": [
      { "name": "a", "type": "line", "elements": 10, "from": [0, 0, -600], "to": [700, 0, 0], "shape": "catenary",
        "length": 1500, "seabed_contact": true, "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e8 } },
      { "name": "b", "type": "line", "elements": 10, "from": [0, 0, -500], "to": [100, 0, -500], "shape": "catenary",
        "length": 400, "seabed_contact": true, "section": { "mass_per_length": 10, "diameter": 0.1, "EA": 1e8 } } ] })");
  EXPECT_NE(e.find("/assemblies/0/shape: no catenary start exists"), std::string::npos) << e;
  EXPECT_NE(e.find("/assemblies/1/shape: no catenary start exists"), std::string::npos) << e;
}
