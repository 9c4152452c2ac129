// `winch`: a drum on a revolute joint that winds a rope (seed 9.2: the hoist
// winch driven by a moment, the force excitation of the crane). theta is the
// drum's rotation about the joint axis from the start, over any number of
// turns (a history variable: drum.hpp); the rope's unstretched length is
// length + payout - radius * theta, so positive rotation hauls in. The rope
// turns the drum back with -T * radius (rope.cpp); the motor adds
// torque(theta') from a torque-speed table, a constant or a motion in time,
// and a regularised Coulomb brake resists theta'. The motor's and brake's
// reactions act on the joint's body1 (the winch frame).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "elements/drum.hpp"
#include "elements/elements.hpp"
#include "elements/joint.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

// A drum turning more than this between two commits cannot be told from a
// turn the other way (the angle is counted from the raw one in (-pi, pi]).
constexpr double kMaxTurnPerStep = 0.75 * M_PI;

class Winch : public ForceElement {
 public:
  DrumLink link;
  const DrumDriven* rope = nullptr;
  std::vector<double> speeds, torques;  // the torque-speed table (rad/s, N m)
  ScalarSource torque_in_time;          // a constant, or a motion in time, where there is no table
  double brake = 0, brake_speed = 0.01;

  double motor(const EvalContext& ctx, double w) const {
    if (speeds.empty()) return torque_in_time(ctx.t);
    if (w <= speeds.front()) return torques.front();
    if (w >= speeds.back()) return torques.back();
    const std::size_t i = std::upper_bound(speeds.begin(), speeds.end(), w) - speeds.begin();
    const double f = (w - speeds[i - 1]) / (speeds[i] - speeds[i - 1]);
    return torques[i - 1] + f * (torques[i] - torques[i - 1]);
  }
  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const double w = link.speed(ctx);
    const double M = motor(ctx, w);
    const double B = brake > 0 ? brake * std::tanh(w / brake_speed) : 0.0;
    const Vec3 a = link.axis(ctx);
    loads.moment(link.drum, (M - B) * a);
    loads.moment(link.frame, -(M - B) * a);
    out[0] = link.angle(ctx);
    out[1] = w;
    out[2] = M;
    out[3] = B;
    out[4] = rope->drum_tension(ctx);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"angle", 1, "rad", "drum rotation about the joint axis from the start, all turns (positive hauls in)"},
            {"speed", 1, "rad/s", "drum speed theta' about the joint axis, relative to the frame"},
            {"torque", 1, "N m", "motor torque on the drum"},
            {"brake", 1, "N m", "brake torque against the drum's rotation"},
            {"tension", 1, "N", "rope tension where it leaves the drum"}};
  }
  std::vector<int> bodies() const override { return {link.frame, link.drum}; }
  // The angle over all turns, the raw angle and the time, at the last commit.
  int history_size() const override { return 3; }
  void init_history(const EvalContext& ctx, double* h) const override {
    h[0] = 0, h[1] = link.raw_angle(ctx), h[2] = ctx.t;
  }
  void commit(const EvalContext& ctx, double* h) const override {
    h[0] = link.angle(ctx);
    h[1] = link.raw_angle(ctx);
    h[2] = ctx.t;
  }
  // The turn since the last commit, from the raw angles, cannot tell a turn
  // of more than pi from one the other way; the drum's speed times the time
  // since then can. Either beyond kMaxTurnPerStep stops the run.
  std::string fault(const EvalContext& ctx) const override {
    if (!ctx.history) return {};
    const double* h = ctx.history + history_offset;
    const double turn = DrumLink::wrap(link.raw_angle(ctx) - h[1]);
    const double swept = std::abs(link.speed(ctx)) * (ctx.t - h[2]);
    if (std::abs(turn) <= kMaxTurnPerStep && swept <= kMaxTurnPerStep) return {};
    std::ostringstream m;
    m << "winch '" << name << "': the drum turned about " << std::max(std::abs(turn), swept)
      << " rad within one step at t = " << ctx.t << " s (speed " << link.speed(ctx) << " rad/s; more than "
      << kMaxTurnPerStep << " rad per step cannot be counted in turns); take smaller steps";
    return m.str();
  }
};

// torque: a number, "=expr" or a motion name (in time), or a table [[speed, torque], ...].
bool read_torque(const ParamReader& r, ModelBuilder& bld, Winch& w) {
  const json& v = r.raw("torque");
  if (!v.is_array()) {
    double x;
    std::string err;
    const bool name = v.is_string() && !v.get<std::string>().empty() && v.get<std::string>()[0] != '=';
    if (!name && !r.parameters().to_number(v, x, err)) {
      r.error("torque", err, short_dump(v), "a number, \"=expression\", scalar motion name or [[speed, torque], ...]");
      return false;
    }
    w.torque_in_time = bld.scalar(v, r.ptr("torque"));
    return true;
  }
  if (v.empty()) {
    r.error("torque", "the torque-speed table is empty", "[]", "[[speed rad/s, torque N m], ...]");
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = r.ptr("torque") + "/" + std::to_string(i);
    double s, m;
    std::string err;
    if (!v[i].is_array() || v[i].size() != 2 || !r.parameters().to_number(v[i][0], s, err) ||
        !r.parameters().to_number(v[i][1], m, err)) {
      bld.diag().error(p, "a row of the torque-speed table is a pair of numbers", short_dump(v[i]),
                       "[speed rad/s, torque N m]");
      ok = false;
      continue;
    }
    if (!w.speeds.empty() && !(s > w.speeds.back())) {
      bld.diag().error(p + "/0", "the speeds of the torque-speed table must increase", short_dump(v[i][0]),
                       "> " + short_dump(v[i - 1][0]));
      ok = false;
    }
    w.speeds.push_back(s), w.torques.push_back(m);
  }
  return ok;
}

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Winch>(r);
  e->link.radius = r.number("radius");
  e->brake = r.number("brake_torque");
  e->brake_speed = r.number("brake_velocity");
  const bool torque_ok = read_torque(r, bld, *e);
  const Constraint* c = bld.constraint(r.str("joint"), r.ptr("joint"));
  ForceElement* f = bld.force(r.str("rope"), r.ptr("rope"), "rope");
  if (!c || !f || !torque_ok || !r.valid()) return;
  const auto* j = dynamic_cast<const RigidJoint*>(c);
  if (!j || j->kind != RigidJoint::Kind::Revolute) {
    r.error("joint", "a winch's drum turns in a revolute joint", "joint '" + c->name + "' of type " + c->type,
            "a revolute joint (its body2 is the drum)");
    return;
  }
  auto* rope = dynamic_cast<DrumDriven*>(f);
  if (!rope) {
    r.error("rope", "a winch winds a rope", "'" + f->name + "' of type " + f->type, "the name of a rope");
    return;
  }
  const BodyDef& drum = bld.model().bodies[j->body2];
  if (drum.kind != BodyKind::Rigid) {
    r.error("joint", "the drum (the joint's body2) must be a rigid body with its inertia",
            "body '" + drum.name + "'", "a rigid body");
    return;
  }
  e->link.frame = j->body1, e->link.drum = j->body2;
  e->link.F1 = j->F1, e->link.F2 = j->F2;
  e->rope = rope;
  Winch* w = e.get();
  w->link.owner = w;
  if (std::string why = rope->attach_drum(&w->link); !why.empty()) {
    r.error("rope", why, "\"" + f->name + "\"", "a rope driven by one winch, one fall at its first point");
    return;
  }
  bld.add_force(std::move(e));
}

}  // namespace

void register_winch(Registry& reg) {
  TypeInfo t;
  t.name = "winch";
  t.category = Category::Force;
  t.summary = "drum on a revolute joint winding a rope: the rope's length loses radius x angle; motor torque from a "
              "torque-speed table, a constant or a motion; regularised Coulomb brake";
  t.params = {param("rope", PType::String, "the rope it winds (listed before the winch in forces); its first path "
                    "point is where the rope leaves the drum").req(),
              param("joint", PType::String, "revolute joint whose body2 is the drum (a rigid body) and body1 the "
                    "winch frame").req(),
              param("radius", PType::Number, "drum radius at the rope's layer").u("m").gt(0).req(),
              param("torque", PType::Any, "motor torque on the drum: a number, \"=expr\" or motion name (in time), "
                    "or a table [[speed rad/s, torque N m], ...] linear between rows and held at its ends")
                  .u("N m").def(0.0),
              param("brake_torque", PType::Number, "Coulomb brake torque against the drum's speed (0: none)")
                  .u("N m").ge(0).def(0.0),
              param("brake_velocity", PType::Number, "drum speed at which the brake reaches tanh(1) = 76 % of "
                    "brake_torque (regularisation)").u("rad/s").gt(0).def(0.01)};
  t.outputs = Winch().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
