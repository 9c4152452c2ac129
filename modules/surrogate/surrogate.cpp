// `surrogate`: quasi-static forces from a trained neural network instead of
// the discrete model they replace (seed 9.3.3: the reel-lay pipeline's forces
// on the reel and ramp as a function of the vessel's pose, the reel angle and
// the paid-out length). The network (net.json, modules/surrogate/mlp.hpp)
// maps inputs read from the state (a revolute joint's angle or speed, a
// body's pose, an expression in t) to outputs, each a channel, and some
// drive loads: a torque about a revolute joint, a force or moment on a body.
// The loads' Jacobian is exact: dy/dx of the network times the inputs'
// derivatives, plus the turn of the load's direction with its body. An input
// that leaves the training range by more than `margin` gives a warning.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "elements/drum.hpp"
#include "elements/joint.hpp"
#include "engine/model_builder.hpp"
#include "modules/modules.hpp"
#include "modules/surrogate/mlp.hpp"

namespace offdyn {
namespace {

using Row6 = Eigen::Matrix<double, 1, 6>;
using Col6 = Eigen::Matrix<double, 6, 1>;

enum class Source { Angle, Speed, X, Y, Z, Roll, Pitch, Yaw, Expr };
enum class LoadKind { Torque, Force, Moment };

struct Input {
  Source kind = Source::Expr;
  DrumLink link;             // joint sources: body1 (frame), body2 (drum) and the joint frames
  int body = 0;              // body sources
  std::shared_ptr<TimeExpression> expr;
  int angle_history = -1;    // Angle: offset of (angle over turns, raw angle, time) in the element's history
  // The network sees scale * source + plus(t): e.g. the pipe paid out at the
  // tensioner less the winding radius times the reel's turn (models/reel).
  double scale = 1;
  std::shared_ptr<TimeExpression> plus;
};

struct Load {
  int output = 0;
  LoadKind kind = LoadKind::Force;
  DrumLink link;        // Torque: about the joint axis on body2, reaction on body1
  int body = 0;         // Force, Moment
  Vec3 dir = Vec3::UnitX(), point = Vec3::Zero();  // unit direction (force) or axis (moment); point body frame
  bool world = false;   // dir in world axes (else body axes: it turns with the body)
  double factor = 1;    // the load is factor * the output (-1: the reaction to a trained holding force)
};

// Rotation angles of a pose as the harmonic motions define them (ZYX: yaw,
// pitch, roll) and the rows of d(yaw, pitch, roll)/d(phi) for a small world
// rotation phi: omega = yaw' ez + pitch' Rz ey + roll' Rz Ry ex.
Mat3 euler_rate_inverse(const Mat3& R) {
  const Vec3 e = matrix_to_euler_zyx(R);
  Mat3 B;
  B.col(0) = Vec3::UnitZ();
  B.col(1) = euler_zyx_to_matrix(e[0], 0, 0) * Vec3::UnitY();
  B.col(2) = euler_zyx_to_matrix(e[0], e[1], 0) * Vec3::UnitX();
  return B.inverse();
}

class Surrogate : public ForceElement {
 public:
  std::shared_ptr<const Mlp> net;
  std::vector<Input> in;
  std::vector<Load> loads_;
  double margin = 0.05;
  int range_history = 0;  // offset of (excess, value, time) per input in the element's history
  bool has_range() const { return net && net->input_min.size() > 0; }

  double angle(const Input& s, const EvalContext& ctx) const {
    const double raw = s.link.raw_angle(ctx);
    if (!ctx.history) return raw;
    const double* h = ctx.history + history_offset + s.angle_history;
    return h[0] + DrumLink::wrap(raw - h[1]);
  }
  double value(const Input& s, const EvalContext& ctx) const {
    return s.scale * source(s, ctx) + (s.plus ? (*s.plus)(ctx.t) : 0.0);
  }
  double source(const Input& s, const EvalContext& ctx) const {
    const BodyKin& k = ctx.body(s.body);
    switch (s.kind) {
      case Source::Angle: return angle(s, ctx);
      case Source::Speed: return s.link.speed(ctx);
      case Source::X: return k.r.x();
      case Source::Y: return k.r.y();
      case Source::Z: return k.r.z();
      case Source::Roll: return matrix_to_euler_zyx(k.R)[2];
      case Source::Pitch: return matrix_to_euler_zyx(k.R)[1];
      case Source::Yaw: return matrix_to_euler_zyx(k.R)[0];
      case Source::Expr: return (*s.expr)(ctx.t);
    }
    return 0;
  }
  void inputs(const EvalContext& ctx, double* x) const {
    for (std::size_t i = 0; i < in.size(); ++i) x[i] = value(in[i], ctx);
  }
  Vec3 direction(const Load& l, const EvalContext& ctx) const {
    if (l.kind == LoadKind::Torque) return l.link.axis(ctx);
    return l.world ? l.dir : Vec3(ctx.body(l.body).R * l.dir);
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    double x[Mlp::kMaxInputs], y[Mlp::kMaxWidth];
    inputs(ctx, x);
    net->evaluate(x, y);
    for (const Load& l : loads_) {
      const Vec3 d = direction(l, ctx) * (l.factor * y[l.output]);
      if (l.kind == LoadKind::Torque) {
        loads.moment(l.link.drum, d);
        loads.moment(l.link.frame, -d);
      } else if (l.kind == LoadKind::Moment) {
        loads.moment(l.body, d);
      } else {
        const BodyKin& k = ctx.body(l.body);
        loads.force_at(l.body, d, k.r + k.R * l.point, k.r);
      }
    }
    const int no = net->output_count();
    std::copy(y, y + no, out);
    std::copy(x, x + in.size(), out + no);
  }

  // The inputs' derivatives: per source up to two bodies, each with the rows
  // dx/d(dr, dphi) (K) and dx/d(v, omega) (C), world axes (JacobianSink).
  struct Deriv {
    int n = 0, body[2] = {0, 0};
    Row6 K[2], C[2];
    void add(int b, const Row6& k, const Row6& c) { body[n] = b, K[n] = k, C[n] = c, ++n; }
  };
  Deriv derivative(const Input& s, const EvalContext& ctx) const {
    Deriv d;
    Row6 k = Row6::Zero(), c = Row6::Zero();
    switch (s.kind) {
      case Source::Angle: {
        // theta = atan2(Q10 - Q01, Q00 + Q11), Q = (R1 F1)^T R2 F2. A turn
        // phi of body2 makes dQ = [a]x Q with a = (R1 F1)^T phi; of body1, -[a]x Q.
        const Mat3 A = ctx.body(s.link.frame).R * s.link.F1;
        const Mat3 Q = A.transpose() * (ctx.body(s.link.drum).R * s.link.F2);
        const double sn = Q(1, 0) - Q(0, 1), cs = Q(0, 0) + Q(1, 1), n2 = sn * sn + cs * cs;
        Vec3 g;
        for (int i = 0; i < 3; ++i) {
          const Mat3 G = skew(Vec3::Unit(i)) * Q;
          g[i] = (cs * (G(1, 0) - G(0, 1)) - sn * (G(0, 0) + G(1, 1))) / n2;
        }
        const Vec3 w = A * g;
        k.tail<3>() = w.transpose();
        d.add(s.link.drum, k, c);
        d.add(s.link.frame, -k, c);
        break;
      }
      case Source::Speed: {  // (omega2 - omega1) . axis, the axis turning with body1
        const Vec3 a = s.link.axis(ctx), rel = ctx.body(s.link.drum).w - ctx.body(s.link.frame).w;
        c.tail<3>() = a.transpose();
        d.add(s.link.drum, k, c);
        Row6 k1 = Row6::Zero();
        k1.tail<3>() = a.cross(rel).transpose();
        d.add(s.link.frame, k1, -c);
        break;
      }
      case Source::X: case Source::Y: case Source::Z:
        k[int(s.kind) - int(Source::X)] = 1;
        d.add(s.body, k, c);
        break;
      case Source::Roll: case Source::Pitch: case Source::Yaw: {
        const Mat3 Bi = euler_rate_inverse(ctx.body(s.body).R);
        const int row = s.kind == Source::Yaw ? 0 : s.kind == Source::Pitch ? 1 : 2;
        k.tail<3>() = Bi.row(row);
        d.add(s.body, k, c);
        break;
      }
      case Source::Expr: break;
    }
    for (int i = 0; i < d.n; ++i) d.K[i] *= s.scale, d.C[i] *= s.scale;
    return d;
  }

  bool has_jacobian() const override { return true; }
  // With y_o the output of a load, W_i = g_i y_o (g: the direction on body
  // i, as a wrench about its origin): dW_i = g_i sum_k dy_o/dx_k dx_k, plus
  // y_o dg_i where g turns with a body (the joint axis with body1, a body-axes
  // direction with its body, the arm of a force with its body).
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    double x[Mlp::kMaxInputs], y[Mlp::kMaxWidth], J[Mlp::kMaxWidth * Mlp::kMaxInputs];
    inputs(ctx, x);
    net->evaluate(x, y, J);
    const int ni = net->input_count();
    Deriv D[Mlp::kMaxInputs];
    for (int k = 0; k < ni; ++k) D[k] = derivative(in[k], ctx);
    for (const Load& l : loads_) {
      const double v = l.factor * y[l.output];
      const Vec3 d = direction(l, ctx);
      int nb = 0, body[2];
      Col6 g[2];
      if (l.kind == LoadKind::Torque) {
        body[0] = l.link.drum, body[1] = l.link.frame, nb = 2;
        g[0] << Vec3::Zero(), d;
        g[1] = -g[0];
        Mat6 K = Mat6::Zero();  // the axis turns with body1: d(axis) = phi1 x axis
        K.bottomRightCorner<3, 3>() = -v * skew(d);
        sink.add(body[0], body[1], K, Mat6::Zero());
        sink.add(body[1], body[1], -K, Mat6::Zero());
      } else {
        body[0] = l.body, nb = 1;
        const BodyKin& kb = ctx.body(l.body);
        Mat6 K = Mat6::Zero();
        if (l.kind == LoadKind::Moment) {
          g[0] << Vec3::Zero(), d;
          if (!l.world) K.bottomRightCorner<3, 3>() = -v * skew(d);
        } else {
          const Vec3 rho = kb.R * l.point, F = v * d;
          g[0] << d, rho.cross(d);
          const Mat3 dF = l.world ? Mat3::Zero() : Mat3(-v * skew(d));
          K.topRightCorner<3, 3>() = dF;
          K.bottomRightCorner<3, 3>() = skew(F) * skew(rho) + skew(rho) * dF;  // d(rho x F), rho = R p turning
        }
        sink.add(body[0], body[0], K, Mat6::Zero());
      }
      for (int k = 0; k < ni; ++k) {
        const double dy = l.factor * J[l.output * ni + k];
        if (dy == 0) continue;
        for (int i = 0; i < nb; ++i)
          for (int j = 0; j < D[k].n; ++j)
            sink.add(body[i], D[k].body[j], (g[i] * dy) * D[k].K[j], (g[i] * dy) * D[k].C[j]);
      }
    }
  }

  std::vector<ChannelSpec> channels() const override {
    std::vector<ChannelSpec> c;
    if (!net) return documented();
    for (const auto& o : net->outputs) c.push_back({o, 1, "", "network output '" + o + "'"});
    for (std::size_t i = 0; i < in.size(); ++i)
      c.push_back({"input." + net->inputs[i], 1, "", "network input " + std::to_string(i) + " as read from the state"});
    return c;
  }
  static std::vector<ChannelSpec> documented() {
    return {{"OUTPUT", 1, "", "each network output, named as in net.json (units as trained)"},
            {"input.INPUT", 1, "", "each network input as read from the state, named as in net.json"}};
  }
  std::vector<int> bodies() const override {
    std::vector<int> b;
    auto add = [&](int i) { if (std::find(b.begin(), b.end(), i) == b.end()) b.push_back(i); };
    for (const Input& s : in) {
      if (s.kind == Source::Angle || s.kind == Source::Speed) add(s.link.frame), add(s.link.drum);
      else if (s.kind != Source::Expr) add(s.body);
    }
    for (const Load& l : loads_) {
      if (l.kind == LoadKind::Torque) add(l.link.frame), add(l.link.drum);
      else add(l.body);
    }
    return b;
  }

  // History: (angle over turns, raw angle, time) at the last commit per
  // joint angle input, then (largest excess beyond the training range as a
  // fraction of it, the input there, the time) per input, over the dynamic
  // stages.
  int history_size() const override { return range_history + (has_range() ? 3 * int(in.size()) : 0); }
  void init_history(const EvalContext& ctx, double* h) const override {
    for (const Input& s : in)
      if (s.kind == Source::Angle)
        h[s.angle_history] = 0, h[s.angle_history + 1] = s.link.raw_angle(ctx), h[s.angle_history + 2] = ctx.t;
    if (has_range())
      for (std::size_t i = 0; i < in.size(); ++i) h[range_history + 3 * i] = 0;
  }
  double excess(std::size_t i, double x) const {
    const double lo = net->input_min[Eigen::Index(i)], hi = net->input_max[Eigen::Index(i)];
    return std::max(lo - x, x - hi) / (hi - lo);
  }
  void commit(const EvalContext& ctx, double* h) const override {
    double x[Mlp::kMaxInputs];
    inputs(ctx, x);  // with the angles of the last commit
    for (std::size_t i = 0; i < in.size(); ++i)
      if (in[i].kind == Source::Angle) {
        double* a = h + in[i].angle_history;
        a[0] = angle(in[i], ctx), a[1] = in[i].link.raw_angle(ctx), a[2] = ctx.t;  // the angle, not scaled
      }
    // Static load steps pass through states that are not the result: only
    // the equilibrium counts there (warnings() looks at it).
    if (!has_range() || ctx.stage_start) return;
    for (std::size_t i = 0; i < in.size(); ++i) {
      double* r = h + range_history + 3 * i;
      if (const double e = excess(i, x[i]); e > r[0]) r[0] = e, r[1] = x[i], r[2] = ctx.t;
    }
  }
  // A joint angle is counted over turns from the raw one in (-pi, pi]: a
  // turn of more than pi between commits cannot be told from one the other
  // way. As the winch does, a turn (or speed times time) beyond 0.75 pi
  // since the last commit stops the run.
  std::string fault(const EvalContext& ctx) const override {
    if (!ctx.history) return {};
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i].kind != Source::Angle) continue;
      const double* a = ctx.history + history_offset + in[i].angle_history;
      const double turn = std::abs(DrumLink::wrap(in[i].link.raw_angle(ctx) - a[1]));
      const double swept = std::abs(in[i].link.speed(ctx)) * (ctx.t - a[2]);
      if (std::max(turn, swept) <= 0.75 * M_PI) continue;
      std::ostringstream m;
      m << "surrogate '" << name << "': the joint of input '" << net->inputs[i] << "' turned about "
        << std::max(turn, swept) << " rad within one step at t = " << ctx.t
        << " s (more than 0.75 pi per step cannot be counted in turns); take smaller steps";
      return m.str();
    }
    return {};
  }
  std::vector<std::pair<int, std::string>> warnings(const EvalContext& ctx) const override {
    std::vector<std::pair<int, std::string>> out;
    if (!has_range()) return out;
    double x[Mlp::kMaxInputs];
    inputs(ctx, x);
    for (std::size_t i = 0; i < in.size(); ++i) {
      double worst = excess(i, x[i]), value = x[i], when = ctx.t;
      if (ctx.history && !ctx.stage_start) {
        const double* r = ctx.history + history_offset + range_history + 3 * i;
        if (r[0] > worst) worst = r[0], value = r[1], when = r[2];
      }
      if (!(worst > margin)) continue;
      std::ostringstream m;
      m << "surrogate '" << name << "': input '" << net->inputs[i] << "' reached " << value << " at t = " << when
        << " s, outside its training range [" << net->input_min[Eigen::Index(i)] << ", "
        << net->input_max[Eigen::Index(i)] << "] by " << 100 * worst << " % of the range (margin " << 100 * margin
        << " %): the network extrapolates there";
      out.push_back({int(i), m.str()});
    }
    return out;
  }
};

// A revolute joint's link (its bodies and frames) for a joint source or a torque.
bool revolute(const ParamReader& r, ModelBuilder& bld, const std::string& key, DrumLink& link) {
  const Constraint* c = bld.constraint(r.str(key), r.ptr(key));
  if (!c) return false;
  const auto* j = dynamic_cast<const RigidJoint*>(c);
  if (!j || j->kind != RigidJoint::Kind::Revolute) {
    r.error(key, "a joint angle, speed or torque needs a revolute joint", "joint '" + c->name + "' of type " + c->type,
            "a revolute joint");
    return false;
  }
  link.frame = j->body1, link.drum = j->body2, link.F1 = j->F1, link.F2 = j->F2;
  return true;
}

bool read_input(const ParamReader& r, ModelBuilder& bld, const Mlp& net, std::size_t i, Input& s) {
  const bool joint = r.has("joint"), body = r.has("body"), expr = r.has("expr");
  if (int(joint) + int(body) + int(expr) != 1) {
    r.error("", "an input reads one thing", "", "one of {\"joint\", \"quantity\"}, {\"body\", \"quantity\"}, {\"expr\"}");
    return false;
  }
  if (r.has("name") && r.str("name") != net.inputs[i]) {
    r.error("name", "the network's input " + std::to_string(i) + " has another name", "\"" + r.str("name") + "\"",
            "\"" + net.inputs[i] + "\" (inputs are taken in the order of net.json)");
    return false;
  }
  s.scale = r.number("scale");
  if (r.has("plus")) {
    s.plus = std::make_shared<TimeExpression>();
    std::string err;
    if (!s.plus->compile(r.str("plus"), bld.parameters(), err)) {
      r.error("plus", err, "\"" + r.str("plus") + "\"", "an expression in t and the scene's parameters");
      return false;
    }
  }
  if (expr) {
    s.kind = Source::Expr;
    s.expr = std::make_shared<TimeExpression>();
    std::string err;
    if (!s.expr->compile(r.str("expr"), bld.parameters(), err)) {
      r.error("expr", err, "\"" + r.str("expr") + "\"", "an expression in t and the scene's parameters");
      return false;
    }
    return true;
  }
  const std::string q = r.has("quantity") ? r.str("quantity") : "";
  if (joint) {
    if (q != "angle" && q != "speed") {
      r.error("quantity", "a joint input is its angle or its speed", "\"" + q + "\"", "\"angle\" or \"speed\"");
      return false;
    }
    s.kind = q == "angle" ? Source::Angle : Source::Speed;
    return revolute(r, bld, "joint", s.link);
  }
  static const char* kPose[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  const auto* at = std::find(std::begin(kPose), std::end(kPose), q);
  if (at == std::end(kPose)) {
    r.error("quantity", "a body input is a coordinate of its pose", "\"" + q + "\"",
            "x, y, z (origin, world) or roll, pitch, yaw (ZYX angles, rad)");
    return false;
  }
  s.kind = Source(int(Source::X) + int(at - std::begin(kPose)));
  s.body = bld.body(r.str("body"), r.ptr("body"));
  if (at - std::begin(kPose) >= 3 && bld.model().bodies[s.body].kind == BodyKind::PointMass) {
    r.error("quantity", "a point mass has no attitude", "\"" + q + "\"", "x, y or z");
    return false;
  }
  return true;
}

bool read_load(const ParamReader& r, ModelBuilder& bld, const Mlp& net, Load& l) {
  const std::string out = r.str("output");
  const auto it = std::find(net.outputs.begin(), net.outputs.end(), out);
  if (it == net.outputs.end()) {
    std::string names;
    for (const auto& n : net.outputs) names += (names.empty() ? "" : ", ") + n;
    r.error("output", "the network has no such output", "\"" + out + "\"", "one of its outputs: " + names);
    return false;
  }
  l.output = int(it - net.outputs.begin());
  l.factor = r.number("factor");
  const std::string kind = r.str("load");
  if (kind == "torque") {
    l.kind = LoadKind::Torque;
    if (!r.has("joint")) return r.error("joint", "a torque acts about a revolute joint", "", "\"joint\": NAME"), false;
    return revolute(r, bld, "joint", l.link);
  }
  l.kind = kind == "force" ? LoadKind::Force : LoadKind::Moment;
  const char* key = l.kind == LoadKind::Force ? "direction" : "axis";
  if (!r.has("body") || !r.has(key)) {
    r.error("", "a " + kind + " acts on a body along a direction", "",
            std::string("\"body\" and \"") + key + "\"" + (l.kind == LoadKind::Force ? " (and \"point\")" : ""));
    return false;
  }
  l.body = bld.body(r.str("body"), r.ptr("body"));
  const Vec3 d = r.vec3(key);
  if (!(d.norm() > 0)) return r.error(key, "a direction must not be zero", "[0, 0, 0]", "a non-zero vector"), false;
  l.dir = d.normalized();
  l.point = r.has("point") ? r.vec3("point") : Vec3::Zero();
  l.world = r.str("frame") == "world";
  const BodyKind bk = bld.model().bodies[l.body].kind;
  if (bk == BodyKind::PointMass && (l.kind == LoadKind::Moment || !l.point.isZero())) {
    r.error(l.kind == LoadKind::Moment ? "load" : "point", "a point mass takes a force at itself only",
            l.kind == LoadKind::Moment ? "\"moment\"" : "a point off its origin", "a force without \"point\"");
    return false;
  }
  return true;
}

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Surrogate>(r);
  e->margin = r.number("margin");
  const std::filesystem::path file = bld.resolve_file(r.str("network"));
  auto net = std::make_shared<Mlp>();
  std::vector<std::string> errors;
  if (!Mlp::read(file, *net, errors)) {
    for (const auto& err : errors)
      r.error("network", "the network file " + file.string() + " has a problem: " + err);
    return;
  }
  const auto inputs = r.items("inputs");
  if (int(inputs.size()) != net->input_count()) {
    std::string names;
    for (const auto& n : net->inputs) names += (names.empty() ? "" : ", ") + n;
    r.error("inputs", "one source per network input, in its order", std::to_string(inputs.size()) + " sources",
            std::to_string(net->input_count()) + " (" + names + ")");
    return;
  }
  bool ok = r.valid();
  e->in.resize(inputs.size());
  int slot = 0;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    ok = read_input(inputs[i], bld, *net, i, e->in[i]) && ok;
    if (e->in[i].kind == Source::Angle) e->in[i].angle_history = slot, slot += 3;
  }
  e->range_history = slot;
  for (const auto& lr : r.items("loads")) {
    Load l;
    if (read_load(lr, bld, *net, l)) e->loads_.push_back(l);
    else ok = false;
  }
  if (!ok) return;
  e->net = std::move(net);
  bld.add_force(std::move(e));
}

}  // namespace

void register_surrogate(Registry& reg) {
  TypeInfo t;
  t.name = "surrogate";
  t.category = Category::Force;
  t.summary = "quasi-static loads from a trained neural network (net.json, docs/surrogate.md): inputs read from "
              "joints, body poses or time; outputs as channels, some driving torques, forces or moments";
  t.params = {
      param("network", PType::String, "the network file (offdyn-mlp/1), relative to the scene's folder").req(),
      param("inputs", PType::ObjectList, "one source per network input, in net.json's order: {\"joint\", "
            "\"quantity\": angle|speed}, {\"body\", \"quantity\": x|y|z|roll|pitch|yaw} or {\"expr\": \"0.2*t\"}")
          .with({param("name", PType::String, "if given, must be the network's name of this input (a check)"),
                 param("joint", PType::String, "a revolute joint: angle of body2 about the axis from the start "
                       "(over turns), or its speed"),
                 param("body", PType::BodyName, "a body: its origin's world coordinate or its ZYX angle"),
                 param("quantity", PType::Choice, "what is read").one_of({"angle", "speed", "x", "y", "z", "roll",
                                                                         "pitch", "yaw"}),
                 param("expr", PType::String, "an expression in t and the scene's parameters"),
                 param("scale", PType::Number, "the network sees scale * the source + plus").def(1.0),
                 param("plus", PType::String, "an expression in t and the scene's parameters added to the scaled "
                       "source (e.g. a paid-out length less radius times a joint's angle)")})
          .req(),
      param("loads", PType::ObjectList, "which outputs drive what: {\"output\", \"load\": torque, \"joint\"}, "
            "{\"output\", \"load\": force, \"body\", \"direction\", \"point\"}, {\"output\", \"load\": moment, "
            "\"body\", \"axis\"}")
          .with({param("output", PType::String, "the network output that gives the load's size").req(),
                 param("load", PType::Choice, "a torque about a revolute joint's axis on its body2 (reaction on "
                       "body1), a force at a point of a body, or a moment on a body").one_of({"torque", "force", "moment"}).req(),
                 param("joint", PType::String, "torque: the revolute joint"),
                 param("body", PType::BodyName, "force, moment: the body loaded"),
                 param("direction", PType::Vec3, "force: its direction (normalised)"),
                 param("axis", PType::Vec3, "moment: its axis (normalised)"),
                 param("point", PType::Vec3, "force: where it acts, body frame").u("m"),
                 param("factor", PType::Number, "the load is this times the output (-1: the reaction to a "
                       "trained holding moment or force)").def(1.0),
                 param("frame", PType::Choice, "axes of direction and axis: the body's (turning with it) or the "
                       "world's").one_of({"body", "world"}).def("body")}),
      param("margin", PType::Number, "an input further outside its training range (input_min, input_max of "
            "net.json) than this fraction of the range gives a warning, once per run").ge(0).def(0.05)};
  t.outputs = Surrogate::documented();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
