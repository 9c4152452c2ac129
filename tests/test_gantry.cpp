// The BOP gantry of seed 9.1 (models/gantry/gantry.json) and the generic
// parts it needs, against closed forms:
// - rail friction (a contact with friction along x only): a block under a
//   slowly rising pull creeps while the pull is below mu N and then follows
//   Coulomb's sliding motion from the moment it reaches mu N; the
//   regularisation error of the friction force shrinks with the slip speed;
// - the travel drive on a calm deck: force input (prescribed_point) needs
//   (m_F + m_L) a(t) + mu (m_F + m_L) g once the gantry slides (V13);
// - a clearance pair: free travel across the gap, then the stiffness beyond
//   (static forces of the leg's stops, and a mass rattling between them);
//   `offset_motion`, the kinematic drive's moving stop;
// - a unilateral support: a leg lifts off when the applied moment passes the
//   value its static share gives, the frame rests on the anti-lift stops
//   beyond the tipping moment and lands again on its static shares;
// - the static leg shares of a rigid frame on four equal springs;
// - output.sums: the sum channel and its errors.
#include <cmath>
#include <cstdio>

#include "engine/scene.hpp"
#include "engine/stages.hpp"
#include "tests/test_util.hpp"

using namespace offdyn;

namespace {

constexpr double kG = 9.81;

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// The shipped scene resolved for a case, with `params` merged into its
// parameters and `forces`, `joints` appended.
json gantry(const std::string& case_name, const json& params = json::object(), const json& forces = json::array(),
            const json& joints = json::array()) {
  const json doc = json::parse(test::read_text(std::string(OFFDYN_SOURCE_DIR) + "/models/gantry/gantry.json"),
                               nullptr, true, true);
  Diagnostics diag;
  json out;
  EXPECT_TRUE(apply_case(doc, case_name, out, diag)) << diag.format("gantry.json", SourceMap{});
  out["parameters"].merge_patch(params);
  for (const auto& f : forces) out["forces"].push_back(f);
  for (const auto& j : joints) out["joints"].push_back(j);
  return out;
}

// Parameters of the shipped scene (numbers only).
double param(const json& scene, const std::string& name) { return scene["parameters"][name].get<double>(); }

// Samples named channels at every output time of every stage.
struct ChannelLog : OutputSink {
  System& sys;
  std::vector<const Channel*> ch;
  std::vector<double> t;
  std::vector<std::vector<double>> rows;
  ChannelLog(System& s, const std::vector<std::string>& names) : sys(s) {
    for (const auto& n : names) {
      ch.push_back(s.model().find_channel(n));
      EXPECT_NE(ch.back(), nullptr) << n;
    }
  }
  void sample(double time, const double* y) override {
    int width = 0;
    for (const Channel* c : ch) width += c->size;
    std::vector<double> row(width);
    sys.sample(time, y, ch, row.data());
    t.push_back(time);
    rows.push_back(row);
  }
  // Column of channel k, component j.
  double at(std::size_t i, std::size_t k, int j = 0) const {
    int col = 0;
    for (std::size_t m = 0; m < k; ++m) col += ch[m]->size;
    return rows[i][col + j];
  }
};

struct SimRun {
  std::unique_ptr<Model> model;
  std::unique_ptr<System> sys;
  std::unique_ptr<ChannelLog> log;
  std::vector<double> y;
  std::string error;
};

SimRun simulate(const json& scene, const std::vector<std::string>& channels) {
  SimRun r;
  r.model = test::compile_ok(scene.dump());
  if (!r.model) return r;
  r.sys = std::make_unique<System>(*r.model);
  r.log = std::make_unique<ChannelLog>(*r.sys, channels);
  r.y = r.sys->initial_state();
  double t = 0;
  r.error = run_stages(*r.model, *r.sys, r.y, t, *r.log);
  return r;
}

// The travel profile of eq. 9.36 (seed/ERRATA.md), tau from the start of travel.
struct Profile {
  double vn = 0.05, Tr = 6;
  double v(double tau) const {
    if (tau <= 0) return 0;
    if (tau >= Tr) return vn;
    const double a = vn / (Tr * Tr), b = vn / (2 * Tr * Tr * Tr);
    return 3 * a * tau * tau - 4 * b * tau * tau * tau;
  }
  double acc(double tau) const { return tau <= 0 || tau >= Tr ? 0 : 6 * vn * tau * (Tr - tau) / (Tr * Tr * Tr); }
};

}  // namespace

// ---- rail friction -------------------------------------------------------

namespace {
// A 1 t block (a point mass: no tilt under the pull, so that its velocity
// is its contact's) on a rail along x (friction mu = 0.02 along x only, as
// the gantry's legs), pulled along x by P = r t.
constexpr double kMu = 0.02, kVeps = 1e-3, kMass = 1000, kRate = 10;
std::string block(const std::string& extra = "") {
  return R"({ "gravity": [0, 0, -9.81],
    "motions": { "pull": { "type": "expr", "value": ")" + num(kRate) + R"(*t", "rate": ")" + num(kRate) + R"(" } },
    "bodies": [ { "name": "block", "type": "point_mass", "mass": 1000, "position": [0, 0, )" + num(-kMass * kG / 1e8) + R"(] } ],
    "forces": [ { "name": "rail", "type": "contact", "body": "block", "points": [[0, 0, 0]],
                  "surface": { "normal": [0, 0, 1], "x_axis": [1, 0, 0] }, "stiffness": 1e8, "damping": 2e5,
                  "friction": { "x": 0.02, "y": 0 }, "friction_velocity": 0.001 },
                { "name": "pull", "type": "external", "body": "block", "force": ["pull", 0, 0] } )" + extra + R"( ],
    "analysis": [ { "type": "dynamic", "t_end": 25, "solver": { "type": "rk4", "dt": 1e-4 } } ],
    "output": { "dt": 0.05 } })";
}
}  // namespace

TEST(GantryRail, ABlockUnderARisingPullSlidesFromMuN) {
  // mu N = 196.2 N is reached at t_c = mu m g / r = 19.62 s. Below it the
  // block creeps at the regularised law's speed v_eps atanh(P / mu N) (the
  // pull rises slowly against the law's relaxation rate mu N (1 - u^2) /
  // (m v_eps), u = P / mu N, so the creep is quasi-static, lagging by
  // m v_eps^2 r / (mu N)^2 / (1 - u^2)^2 (0.26 um/s at rest, 5 % of v_eps at
  // u = 0.9); the next order of the lag is below 5 % of it there.
  // From t_c on, Coulomb's law gives m v' = r t - mu N, v = r (t - t_c)^2 / (2 m):
  // the regularised block leads it by the few v_eps it had at t_c (the
  // transition lasts about sqrt(m v_eps / r) = 0.3 s), so 5 s later (v = 125
  // v_eps) it is within 10 v_eps of it, and its acceleration is Coulomb's to
  // the integrator's accuracy (tanh(125) = 1 in doubles).
  SimRun r = simulate(json::parse(block()), {"block.velocity", "rail.friction_force", "rail.normal_force"});
  ASSERT_TRUE(r.model);
  ASSERT_EQ(r.error, "");
  const double muN = kMu * kMass * kG, tc = muN / kRate;
  int checked = 0;
  for (std::size_t i = 0; i < r.log->t.size(); ++i) {
    const double t = r.log->t[i], v = r.log->at(i, 0, 0), P = kRate * t;
    EXPECT_NEAR(r.log->at(i, 2), kMass * kG, 1e-6 * kMass * kG);  // the pull is along the rail plane: N = m g
    EXPECT_LE(std::abs(r.log->at(i, 1, 0)), muN * (1 + 1e-12));     // friction never beyond mu N
    if (P < 0.9 * muN && t > 1) {
      // quasi-static creep, and its lag behind the rising pull to first order
      const double u = P / muN, lag = -kMass * kVeps * kVeps * kRate / (muN * muN) / ((1 - u * u) * (1 - u * u));
      EXPECT_NEAR(v, kVeps * std::atanh(u) + lag, 0.05 * std::abs(lag) + 1e-12) << "t = " << t;
      ++checked;
    }
    if (t > tc + 4.0) {
      const double vc = kRate * (t - tc) * (t - tc) / (2 * kMass);
      EXPECT_GT(v, vc);  // the regularised block is ahead of Coulomb's, never behind
      EXPECT_LT(v - vc, 10 * kVeps) << "t = " << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
  // The pull at which the block reaches 10 v_eps: Coulomb's law gives
  // mu N + sqrt(20 m v_eps r) = mu N + 14.1 N; the regularised block, ahead,
  // reaches it a little earlier, but not before the pull reaches mu N.
  for (std::size_t i = 0; i < r.log->t.size(); ++i)
    if (r.log->at(i, 0, 0) > 10 * kVeps) {
      const double P = kRate * r.log->t[i];
      std::printf("breakaway (v > 10 v_eps) at P = %.2f N = %.4f mu N\n", P, P / muN);
      EXPECT_GT(P, muN);
      EXPECT_LT(P, muN + std::sqrt(20 * kMass * kVeps * kRate) + kRate * 0.05);
      break;
    }
}

TEST(GantryRail, FrictionErrorShrinksWithSlipSpeedAndLeavesTheRailFreeAcross) {
  // Sliding at v along the rail the friction is mu N tanh(v / v_eps): its
  // shortfall from mu N is 1 - tanh(v/v_eps) <= 2 exp(-2 v / v_eps), which
  // falls below 1e-3 at 3.8 v_eps and 1e-8 at 9.6 v_eps. Across the rail (y)
  // there is no friction at any speed.
  test::Probe p(block());
  ASSERT_TRUE(p.model);
  double last = 1;
  for (double v : {0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3, 16e-3, 50e-3}) {
    p.set_velocity("block", Vec3(v, 0.3, 0));
    const auto F = p.ch("rail.friction_force");
    const double N = p.ch("rail.normal_force")[0];
    EXPECT_NEAR(N, kMass * kG, 1e-9 * kMass * kG);
    const double err = 1 + F[0] / (kMu * N);  // F[0] < 0: against the motion
    std::printf("v = %5.1f v_eps: friction %.6f mu N, shortfall %.3e\n", v / kVeps, -F[0] / (kMu * N), err);
    EXPECT_GE(err, 0);
    EXPECT_LT(err, last);
    EXPECT_LE(err, 2 * std::exp(-2 * v / kVeps) * (1 + 1e-9) + 4e-16);  // + round-off of 1 + F/(mu N)
    EXPECT_EQ(F[1], 0.0);
    last = err;
  }
  EXPECT_LT(last, 4e-16);
}

// ---- the travel drive on a calm deck --------------------------------------

namespace {
// Z3-M1F-C0 on a calm deck without wind, travel from t = 0.
json calm_travel(bool load_fixed) {
  json joints = json::array();
  if (load_fixed)
    joints.push_back({{"name", "bop_fixed"}, {"type", "fixed"}, {"body1", "frame"}, {"body2", "load"}});
  json s = gantry("Z3-M1F-C0", {{"A_heave", 0}, {"A_roll", 0}, {"wind_speed", 0}, {"t0", 0}}, json::array(), joints);
  s["analysis"][1]["t_end"] = 9;
  s["output"].erase("channels");
  return s;
}
}  // namespace

TEST(GantryDrive, ForceInputOnACalmDeckIsInertiaPlusFriction) {
  // V13. With the load fixed to the frame (one rigid body of M = 660 t) and
  // the drives moving P1 and P4 as delta(t), the gantry accelerates at
  // a(t) = 6 v_n t (T_r - t) / T_r^3 along the rail, and the only other
  // forces along it are the legs' friction, mu N_i tanh(v / v_eps) each,
  // summing to mu M g once it slides (the normal forces shift between the
  // legs under the inertia's moment, but their sum stays M g on a calm deck).
  // So drive1 + drive4 = M a(t) + mu M g. Two checks once v > 20 v_eps
  // (t > 2.3 s, where tanh differs from 1 by 1e-17):
  // - the momentum balance with the centre of mass's own acceleration and
  //   the normal forces' sum, m a_x + mu (M g + m a_z) summed over the two
  //   bodies: exact but for the integrator (rk4 at 0.25 ms: 1e-3 N);
  // - the closed form M a(t) + mu M g: the jerk steps of eq. 9.36 at t = 0
  //   and T_r (6 v_n / T_r^2 = 8.3 mm/s^3) set the frame pitching on its
  //   supports (omega = 38 rad/s, lightly damped), which moves the centre of
  //   mass 12 m up by about (jerk / omega) = 2.2e-4 m/s^2: 145 N, 1.8 % of
  //   M a_max = 8.25 kN, which the closed form leaves out; 3 % is allowed.
  SimRun r = simulate(calm_travel(true), {"drive1.force", "drive4.force", "frame.acceleration", "load.acceleration"});
  ASSERT_TRUE(r.model);
  ASSERT_EQ(r.error, "");
  const json s = calm_travel(true);
  const double mF = param(s, "m_F"), mL = param(s, "m_L"), M = mF + mL, mu = param(s, "mu");
  const Profile pr;
  double worst_balance = 0, worst_closed = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.log->t.size(); ++i) {
    const double t = r.log->t[i];
    if (pr.v(t) < 20e-3 && t < pr.Tr) continue;  // not sliding yet: v < 20 v_eps
    const double F = r.log->at(i, 0, 0) + r.log->at(i, 1, 0);
    const double max = mF * r.log->at(i, 2, 0) + mL * r.log->at(i, 3, 0);
    const double maz = mF * r.log->at(i, 2, 2) + mL * r.log->at(i, 3, 2);
    worst_balance = std::max(worst_balance, std::abs(F - (max + mu * (M * kG + maz))));
    worst_closed = std::max(worst_closed, std::abs(F - (M * pr.acc(t) + mu * M * kG)));
    ++n;
  }
  const double Ma = M * 1.5 * pr.vn / pr.Tr;
  std::printf("drive force: momentum balance worst %.2e N; against M a + mu M g worst %.1f N = %.2f %% of M a_max = %.0f N "
              "(mu M g = %.0f N; %d samples)\n", worst_balance, worst_closed, 100 * worst_closed / Ma, Ma, mu * M * kG, n);
  EXPECT_GT(n, 600);
  EXPECT_LT(worst_balance, 1.0);
  EXPECT_LT(worst_closed, 0.03 * Ma);
}

TEST(GantryDrive, WithTheLoadHangingTheDriveCarriesTheLoadsOwnAcceleration) {
  // With the load on its ropes it lags and swings (a pendulum of 7.2 m), so
  // the drive force is m_F a_F + m_L a_L + mu (M g + m_F a_Fz + m_L a_Lz)
  // with each body's own acceleration: the ropes and guides pass the load's
  // inertia to the frame. The balance is exact but for the integrator; the
  // load's acceleration differs from the frame's by a good part of a(t).
  SimRun r = simulate(calm_travel(false), {"drive1.force", "drive4.force", "frame.acceleration", "load.acceleration"});
  ASSERT_TRUE(r.model);
  ASSERT_EQ(r.error, "");
  const json s = calm_travel(false);
  const double mF = param(s, "m_F"), mL = param(s, "m_L"), mu = param(s, "mu");
  const Profile pr;
  double worst = 0, swing = 0;
  for (std::size_t i = 0; i < r.log->t.size(); ++i) {
    const double t = r.log->t[i];
    if (pr.v(t) < 20e-3 && t < pr.Tr) continue;
    const double F = r.log->at(i, 0, 0) + r.log->at(i, 1, 0);
    const double aF = r.log->at(i, 2, 0), aFz = r.log->at(i, 2, 2), aL = r.log->at(i, 3, 0), aLz = r.log->at(i, 3, 2);
    worst = std::max(worst, std::abs(F - (mF * aF + mL * aL + mu * ((mF + mL) * kG + mF * aFz + mL * aLz))));
    swing = std::max(swing, std::abs(aL - pr.acc(t)));
  }
  std::printf("hanging load: momentum balance worst %.2e N; the load's acceleration differs from a(t) by up to %.5f m/s^2\n",
              worst, swing);
  EXPECT_GT(swing, 0.1 * 1.5 * pr.vn / pr.Tr);  // the load does swing: the fixed-load closed form would not hold
  EXPECT_LT(worst, 1.0);
}

// ---- clearances ------------------------------------------------------------

TEST(GantryClearance, LegStopsAreFreeWithinTheGapAndStiffBeyond) {
  // The frame moved sideways by d (a pure translation): each leg's lateral
  // force is 0 for |d| <= gap and -k_y (|d| - gap) sgn d beyond; C1 has
  // gap = 1 cm at every leg, C2 2 cm at legs 2 and 3. Velocities are zero,
  // so neither damping nor friction acts; the support's normal force is
  // vertical, so leg N's y force is its stops' alone.
  for (const auto& [case_name, gaps] : std::vector<std::pair<std::string, std::array<double, 4>>>{
           {"Z1-M0-C0", {0, 0, 0, 0}}, {"Z1-M0-C1", {0.01, 0.01, 0.01, 0.01}}, {"Z3-M1F-C2", {0.01, 0.02, 0.02, 0.01}}}) {
    const json s = gantry(case_name);
    test::Probe p(s.dump());
    ASSERT_TRUE(p.model);
    const double ky = param(s, "k_y");
    const BodyDef& frame = p.model->bodies[p.model->body_index.at("frame")];
    const double y0 = p.y[frame.state_offset + rigid_layout::r + 1];
    for (double d : {-0.03, -0.015, -0.005, 0.0, 0.004, 0.0099, 0.0101, 0.012, 0.025}) {
      p.y[frame.state_offset + rigid_layout::r + 1] = y0 + d;
      p.eval();
      for (int leg = 1; leg <= 4; ++leg) {
        const double gap = gaps[leg - 1];
        const double expected = std::abs(d) <= gap ? 0.0 : -ky * (std::abs(d) - gap) * (d > 0 ? 1 : -1);
        // The stops measure d along the deck's y from the rail point: exact up to round-off of y ~ 10 m.
        EXPECT_NEAR(p.ch("leg" + std::to_string(leg) + ".force")[1], expected, ky * 1e-12)
            << case_name << " leg " << leg << " d = " << d;
      }
    }
  }
}

namespace {
// A 1 t point mass between two opposed one-sided stops with gap g (as a leg's
// lateral pair), started at the centre at v0, undamped.
constexpr double kGap = 0.01, kV0 = 0.05, kKStop = 1e7, kM = 1000;
std::string rattle() {
  const std::string stop = R"("type": "clearance", "from": [0, 0, 0], "to": "m", "axis": [0, 1, 0], "gap": 0.01, "stiffness": 1e7)";
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 1000, "velocity": [0, 0.05, 0] } ],
    "forces": [ { "name": "pos", "side": "positive", )" + stop + R"( }, { "name": "neg", "side": "negative", )" + stop + R"( } ],
    "analysis": [ { "type": "dynamic", "t_end": 1.3, "solver": { "type": "rk4", "dt": 1e-5 } } ],
    "output": { "dt": 1e-4 } })";
}
}  // namespace

TEST(GantryClearance, AMassRattlesFreelyAcrossTheGapAndBouncesOffTheStiffness) {
  // Free flight from the centre to the stop takes g / v0 = 0.2 s; the contact
  // is half a period of the stop's spring, pi sqrt(m / k) = 31.4 ms, pressing
  // in by v0 sqrt(m / k) = 0.5 mm with a peak force v0 sqrt(k m) = 5 kN; it
  // comes back at -v0 and reaches the other stop 2 g / v0 later. RK4 at 1e-5 s
  // resolves the contact with 3000 steps: the event times are found to the
  // output interval, 1e-4 s, and the peaks to 1e-3.
  SimRun r = simulate(json::parse(rattle()), {"m.position", "m.velocity", "pos.normal_force", "neg.normal_force"});
  ASSERT_TRUE(r.model);
  ASSERT_EQ(r.error, "");
  const double tc = M_PI * std::sqrt(kM / kKStop), t_free = kGap / kV0;
  double t_first = -1, t_leave = -1, t_other = -1, peak = 0, deepest = 0;
  for (std::size_t i = 0; i < r.log->t.size(); ++i) {
    const double t = r.log->t[i], y = r.log->at(i, 0, 1), fp = r.log->at(i, 2), fn = r.log->at(i, 3);
    if (t < t_free - 1e-3) {  // free flight: no force, constant speed
      EXPECT_EQ(fp, 0.0);
      EXPECT_NEAR(y, kV0 * t, 1e-12);
    }
    if (fp > 0 && t_first < 0) t_first = t;
    if (t_first > 0 && t_leave < 0 && fp == 0) t_leave = t;
    if (fn < 0 && t_other < 0) t_other = t;
    peak = std::max(peak, fp);
    deepest = std::max(deepest, y - kGap);
  }
  std::printf("contact at %.4f s (%.4f), left at %.4f s (%.4f), other stop at %.4f s (%.4f); peak %.1f N (%.1f), "
              "depth %.4e m (%.4e)\n",
              t_first, t_free, t_leave, t_free + tc, t_other, 3 * t_free + tc, peak, kV0 * std::sqrt(kKStop * kM),
              deepest, kV0 * std::sqrt(kM / kKStop));
  EXPECT_NEAR(t_first, t_free, 1.5e-4);
  EXPECT_NEAR(t_leave, t_free + tc, 2e-4);
  EXPECT_NEAR(t_other, 3 * t_free + tc, 3e-4);
  EXPECT_NEAR(peak, kV0 * std::sqrt(kKStop * kM), 1e-3 * kV0 * std::sqrt(kKStop * kM));
  EXPECT_NEAR(deepest, kV0 * std::sqrt(kM / kKStop), 1e-3 * kV0 * std::sqrt(kM / kKStop));
  EXPECT_NEAR(r.log->at(r.log->t.size() - 1, 1, 1) , -kV0, 1e-6);  // after the first bounce, before the second ends
}

TEST(GantryClearance, OffsetMotionMovesTheStop) {
  // A drive: gap 0, the stop moved by delta(t) = 0.1 t^2 (rate 0.2 t). At
  // t = 2 with the point 0.1 m forward and moving at 0.3 m/s: d = 0.1 - 0.4,
  // d' = 0.3 - 0.4, so the force on the point is -k d - c d' along x.
  test::Probe p(R"({ "gravity": [0, 0, 0],
    "motions": { "delta": { "type": "expr", "value": "0.1*t^2", "rate": "0.2*t" } },
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 10, "position": [0.1, 0, 0], "velocity": [0.3, 0, 0] } ],
    "forces": [ { "name": "drive", "type": "clearance", "from": [0, 0, 0], "to": "m", "axis": [1, 0, 0], "gap": 0,
                  "stiffness": 1000, "damping": 50, "offset": 0.1, "offset_motion": "delta" } ] })");
  ASSERT_TRUE(p.model);
  const double d = 0.1 - 0.1 - 0.4, dd = 0.3 - 0.4;
  EXPECT_NEAR(p.ch("drive.extension", 2.0)[0], d, 1e-15);
  EXPECT_NEAR(p.ch("drive.force", 2.0)[0], -1000 * d - 50 * dd, 1e-11);
  EXPECT_NEAR(p.ch("drive.normal_force", 2.0)[0], 1000 * d + 50 * dd, 1e-11);
  EXPECT_EQ(p.ch("drive.force", 0.0)[0], 0.0);  // t = 0: exactly at the stop (d = 0, gap 0): no force either way
}

// ---- the supports: static shares, lift-off and landing ---------------------

namespace {
// The vertical reactions of a rigid frame on four equal springs at the
// corners (+-a', +-b') of a rectangle centred at O: the deflections are a
// plane, so F_i = W/4 + x_i Sx / (4 a'^2) + y_i Sy / (4 b'^2), where Sx and Sy
// are the moments the legs must carry about O's axes: W times the centre
// of mass's offset from O, plus the overturning moments of horizontal loads
// (wind) at their heights above the feet.
struct Shares {
  Vec3 feet[4];
  double F[4];
};
Shares shares(System& sys, double W, const Vec3& com, const std::vector<std::pair<Vec3, Vec3>>& horizontal) {
  Shares s;
  const Model& m = sys.model();
  const BodyKin& kin = sys.workspace().kin[m.body_index.at("frame")];
  const BodyDef& frame = m.bodies[m.body_index.at("frame")];
  Vec3 O = Vec3::Zero();
  for (int i = 0; i < 4; ++i) {
    s.feet[i] = kin.r + kin.R * frame.markers.at("P" + std::to_string(i + 1));
    O += s.feet[i] / 4;
  }
  double Sx = W * (com.x() - O.x()), Sy = W * (com.y() - O.y());
  for (const auto& [x, F] : horizontal) {  // a horizontal force F at x, above the feet
    Sx += (x.z() - O.z()) * F.x();
    Sy += (x.z() - O.z()) * F.y();
  }
  double a2 = 0, b2 = 0;
  for (int i = 0; i < 4; ++i) a2 += std::pow(s.feet[i].x() - O.x(), 2) / 4, b2 += std::pow(s.feet[i].y() - O.y(), 2) / 4;
  for (int i = 0; i < 4; ++i)
    s.F[i] = W / 4 + (s.feet[i].x() - O.x()) * Sx / (4 * a2) + (s.feet[i].y() - O.y()) * Sy / (4 * b2);
  return s;
}
}  // namespace

TEST(GantrySupports, StaticLegSharesFollowFromTheCentreOfMassAndTheWind) {
  // The base case's statics, without wind and as shipped (Z1: 10 m/s along
  // the rails): the legs carry (m_F + m_L) g, and each leg's share is the
  // rigid frame's on four equal springs. Newton stops at 1e-6 of the weight
  // (6.5 N); the small rotations the formula neglects (1e-5 rad) leave less.
  for (double wind : {0.0, 10.0}) {
    json s = gantry("Z1-M0-C0", {{"wind_speed", wind}});
    s["analysis"] = json::array({{{"type", "static"}}});
    auto m = test::compile_ok(s.dump());
    ASSERT_TRUE(m);
    System sys(*m);
    std::vector<double> y = sys.initial_state();
    double t = 0;
    ASSERT_EQ(test::run_stages(*m, sys, y, t), "");
    const double mF = param(s, "m_F"), mL = param(s, "m_L"), W = (mF + mL) * kG;
    const Vec3 com = (mF * Vec3(test::channel_value(sys, "frame.position", t, y).data()) +
                      mL * Vec3(test::channel_value(sys, "load.position", t, y).data())) / (mF + mL);
    std::vector<std::pair<Vec3, Vec3>> wind_loads;
    for (const std::string b : {"frame", "load"}) {
      const auto& k = sys.workspace().kin[m->body_index.at(b)];
      const Vec3 point = b == "frame" ? k.r + k.R * Vec3(0, 0, param(s, "z_wind_frame") - param(s, "zF")) : k.r;
      wind_loads.push_back({point, Vec3(test::channel_value(sys, "wind_" + b + ".force", t, y).data())});
    }
    test::channel_value(sys, "leg1.force", t, y);  // evaluate once more at the equilibrium
    const Shares expect = shares(sys, W, com, wind_loads);
    double total = 0;
    for (int i = 0; i < 4; ++i) {
      const double Fz = test::channel_value(sys, "leg" + std::to_string(i + 1) + ".force", t, y)[2];
      std::printf("wind %2.0f m/s: leg %d carries %.1f N, the rigid frame on four springs %.1f N (%+.2e)\n", wind, i + 1,
                  Fz, expect.F[i], Fz / expect.F[i] - 1);
      EXPECT_NEAR(Fz, expect.F[i], 1e-5 * W);
      total += Fz;
    }
    EXPECT_NEAR(total, W, 1e-6 * W);
  }
}

TEST(GantrySupports, ALegLiftsOffBeyondTheTippingMomentAndLandsAgain) {
  // Calm deck, no wind, the load fixed to the frame (one rigid body), and a
  // moment M(t) = 1.3 M_tip sin^2(pi t / T) about the rail direction x for
  // T = 20 s, lifting the +y rail's legs (1 and 2). While all four stand,
  // each +y leg sheds M / (4 b) of its static share, so the lighter one
  // lifts at M = 4 b F_s; on three legs the other carries
  // (W (b + y_c) - M) / (2 b) and lifts at the tipping moment
  // M_tip = W (b + y_c) about the -y rail. Beyond it the frame rests on the
  // +y legs' anti-lift stops; after the pulse it lands on its static shares.
  // The pulse is slow against the supports' vertical modes (periods of
  // 0.05-0.08 s): quasi-static to 1e-4 of the shares, 1 % near the switches.
  json joints = json::array({{{"name", "bop_fixed"}, {"type", "fixed"}, {"body1", "frame"}, {"body2", "load"}}});
  json s = gantry("Z1-M0-C0", {{"A_heave", 0}, {"A_pitch", 0}, {"wind_speed", 0}}, json::array(), joints);
  const double mF = param(s, "m_F"), mL = param(s, "m_L"), W = (mF + mL) * kG, b = param(s, "b");
  const double yc = mF * param(s, "yF") / (mF + mL), Mtip = W * (b + yc), T = 20;
  s["motions"]["tilt"] = {{"type", "expr"}, {"value", num(1.3 * Mtip) + "*(t < " + num(T) + " ? sin(pi*t/" + num(T) + ")^2 : 0)"}};
  s["forces"].push_back({{"name", "tilt"}, {"type", "external"}, {"body", "frame"}, {"moment", {"tilt", 0, 0}}});
  s["analysis"][1]["t_end"] = T + 4;
  s["output"]["dt"] = 0.02;
  s["output"].erase("channels");
  std::vector<std::string> ch;
  for (int i = 1; i <= 4; ++i)
    ch.push_back("leg" + std::to_string(i) + "_support.normal_force"),
        ch.push_back("leg" + std::to_string(i) + "_antilift.normal_force"),
        ch.push_back("leg" + std::to_string(i) + "_support.penetration");
  ch.push_back("tilt.moment");
  ch.push_back("frame.euler_zyx");
  ch.push_back("frame.position");
  ch.push_back("load.position");
  SimRun r = simulate(s, ch);
  ASSERT_TRUE(r.model);
  ASSERT_EQ(r.error, "");
  const ChannelLog& L = *r.log;
  auto N = [&](std::size_t i, int leg) { return L.at(i, 3 * (leg - 1)); };
  auto lift = [&](std::size_t i, int leg) { return L.at(i, 3 * (leg - 1) + 1); };
  auto pen = [&](std::size_t i, int leg) { return L.at(i, 3 * (leg - 1) + 2); };
  auto M = [&](std::size_t i) { return L.at(i, 12, 0); };
  // The frame's roll since the equilibrium, and the height of the centre of
  // mass above the feet: tilted by phi, the weight moves sideways by h phi
  // and adds W h phi to the moment (second order: 1.3 mm, 3e-4 of W b at
  // half the tipping moment, more than the 1e-4 the shares are checked to).
  auto roll = [&](std::size_t i) { return L.at(i, 13, 0) - L.at(0, 13, 0); };
  const double h = (mF * L.at(0, 14, 2) + mL * L.at(0, 15, 2)) / (mF + mL);  // the feet are at z = 0 to 2 mm
  // Static shares: the first sample (the equilibrium the dynamic stage starts from).
  const double F1 = N(0, 1), F2 = N(0, 2);
  const int first = F1 < F2 ? 1 : 2, second = 3 - first;
  const double M1 = 4 * b * std::min(F1, F2);
  double M_first = -1, M_both = -1, worst_share = 0;
  bool rested = false;
  for (std::size_t i = 1; i < L.t.size(); ++i) {
    const double t = L.t[i];
    if (M(i) < 0.9 * M1 && t < T / 2) {
      const double Mt = M(i) + W * h * roll(i);
      EXPECT_NEAR(N(i, 1), F1 - Mt / (4 * b), 1e-4 * F1) << "t = " << t;
      EXPECT_NEAR(N(i, 2), F2 - Mt / (4 * b), 1e-4 * F2) << "t = " << t;
      worst_share = std::max({worst_share, std::abs(N(i, 1) - F1 + Mt / (4 * b)), std::abs(N(i, 2) - F2 + Mt / (4 * b))});
    }
    if (t < T / 2 && M_first < 0 && N(i, first) == 0) M_first = M(i);
    if (t < T / 2 && M_both < 0 && N(i, 1) == 0 && N(i, 2) == 0) M_both = M(i);
    if (M(i) > 1.02 * Mtip) {
      EXPECT_EQ(N(i, 1), 0.0);
      EXPECT_EQ(N(i, 2), 0.0);
      EXPECT_LT(pen(i, 1), 0.0);  // lifted off
      EXPECT_LT(pen(i, 2), 0.0);
      rested |= lift(i, 1) > 0 && lift(i, 2) > 0;  // held down by the anti-lift stops
    }
    if (M(i) < 0.98 * Mtip && t < T / 2) {  // rising: the second leg still stands
      EXPECT_GT(N(i, second), 0.0) << "t = " << t;
    }
  }
  std::printf("standing: shares within %.1f N of F_s - M/(4b); first lift-off (leg %d) at M = %.4f MN m "
              "(4 b F_s = %.4f); both at %.4f MN m (M_tip = %.4f)\n", worst_share, first,
              M_first / 1e6, M1 / 1e6, M_both / 1e6, Mtip / 1e6);
  EXPECT_NEAR(M_first, M1, 0.01 * M1);
  EXPECT_NEAR(M_both, Mtip, 0.02 * Mtip);
  EXPECT_TRUE(rested);
  // Landed: every leg back on its static share, the stops free.
  const std::size_t e = L.t.size() - 1;
  for (int leg = 1; leg <= 4; ++leg) {
    EXPECT_NEAR(N(e, leg), N(0, leg), 1e-4 * N(0, leg)) << "leg " << leg;
    EXPECT_EQ(lift(e, leg), 0.0);
  }
}

// ---- output.sums -------------------------------------------------------------

namespace {
std::string two_springs(const std::string& sums, const std::string& channels = "") {
  return R"({ "gravity": [0, 0, 0],
    "bodies": [ { "name": "m", "type": "point_mass", "mass": 1, "position": [0.1, 0.2, 0.3] } ],
    "forces": [ { "name": "s1", "type": "spring_damper", "from": [1, 0, 0], "to": "m", "stiffness": 10, "free_length": 0.5 },
                { "name": "s2", "type": "spring_damper", "from": [0, 2, 0], "to": "m", "stiffness": 30, "free_length": 1 } ],
    "output": { )" + (channels.empty() ? "" : "\"channels\": " + channels + ", ") + "\"sums\": " + sums + " } }";
}
}  // namespace

TEST(SumChannels, AddTheirTermsComponentByComponent) {
  test::Probe p(two_springs(R"({ "springs.force": ["s1.force", "s2.force"], "all.tension": ["s*.tension"] })"));
  ASSERT_TRUE(p.model);
  const auto f1 = p.ch("s1.force"), f2 = p.ch("s2.force"), sum = p.ch("springs.force");
  ASSERT_EQ(sum.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(sum[j], f1[j] + f2[j]);
  EXPECT_EQ(p.ch("all.tension")[0], p.ch("s1.tension")[0] + p.ch("s2.tension")[0]);
  // The net force on the mass is what the two springs apply.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(sum[j], p.load("m").force[j], 1e-14);
  const Channel* c = p.model->find_channel("springs.force");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->object, "springs");
  EXPECT_EQ(c->object_type, "sum");
  EXPECT_EQ(c->unit, "N");
  EXPECT_TRUE(c->vector());
}

TEST(SumChannels, BadSumsAreReportedWithTheirPointers) {
  const std::string e = test::compile_errors(two_springs(R"({
      "a.force": ["s1.force", "s3.force"],
      "b.force": ["s1.force", "s2.tension"],
      "c.force": ["m.position"],
      "s1.force": ["s2.force"],
      "nodot": ["s1.force"],
      "d.force": [],
      "e.force": ["s*.force", "s1.force"] })", R"(["a.force", "a.force.x", "s1.force", "nodot"])"));
  EXPECT_NE(e.find("/output/sums/a.force/1: no element channel matches 's3.force'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 's1.force'"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/b.force/1: channel 's2.tension' does not add to 's1.force'"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/c.force/0: only element channels"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/s1.force: a channel named 's1.force' exists already"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/nodot: a sum is named OBJECT.QUANTITY"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/d.force: a sum lists the channels it adds"), std::string::npos) << e;
  EXPECT_NE(e.find("/output/sums/e.force/1: channel 's1.force' is in the sum twice"), std::string::npos) << e;
  // One error per cause: output.channels naming a sum that had errors are not reported again.
  EXPECT_EQ(e.find("/output/channels/"), std::string::npos) << e;
}

TEST(SumChannels, TheGantrysLegForceIsItsSupportsSum) {
  // leg1.force of the shipped scene is its four parts summed, at the start.
  test::Probe p(gantry("Z3-M0-C1").dump());
  ASSERT_TRUE(p.model);
  const auto leg = p.ch("leg1.force");
  Vec3 parts = Vec3::Zero();
  for (const char* e : {"leg1_support", "leg1_lateral_pos", "leg1_lateral_neg", "leg1_antilift"})
    parts += Vec3(p.ch(std::string(e) + ".force").data());
  for (int j = 0; j < 3; ++j) EXPECT_EQ(leg[j], parts[j]);
  EXPECT_GT(leg[2], 1e6);  // the frame starts pressed into its supports by its share of the weight
}

TEST(GantryScene, EveryCaseOfTheContractCompilesWithItsChannels) {
  // The case and channel names are a contract (issue 15): other tools use
  // them as written.
  for (const char* c : {"Z1-M0-C0", "Z2-M0-C0", "Z3-M0-C0", "Z1-M0-C1", "Z2-M0-C1", "Z3-M0-C1", "Z3-M1K-C0",
                        "Z3-M1F-C0", "Z3-M1K-C1", "Z3-M1F-C1", "Z3-M1F-C2"}) {
    auto m = test::compile_ok(gantry(c).dump());
    ASSERT_TRUE(m) << c;
    for (const char* ch : {"leg1.force", "leg2.force", "leg3.force", "leg4.force", "drive1.force", "drive4.force",
                           "rope1.tension", "rope2.tension", "load.euler_zyx", "guides.force", "guide_A1_x.force"})
      EXPECT_NE(m->find_channel(ch), nullptr) << c << ": " << ch;
    // M1F drives are joints (prescribed_point), the others clearances with the travel motion
    const bool force_input = std::string(c).find("M1F") != std::string::npos;
    EXPECT_EQ(m->find_constraint("drive1") != nullptr, force_input) << c;
  }
}
