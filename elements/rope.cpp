// `rope`: a tension-only rope along a path of points on any bodies. Its
// stiffness follows the current unstretched length L = length + payout(t),
// EA/L (seed eq. 9.69); damping acts on the rate of elongation (seed eq.
// 9.33, as corrected in ERRATA). Segment i is reeved with parts[i] falls.
// Hauled in to its floor (L <= min_length) the rope stops the run (fault):
// EA/L would grow without bound. An intermediate path point may be a sheave
// with a radius (the rope is tangent to it and wraps r*theta) and a loss
// (efficiency, or capstan friction T_high/T_low = exp(mu theta)); the loss
// raises the tension on the side the rope runs to (rope_path.hpp). A `winch`
// may wind the rope's first end onto a drum (drum.hpp): the unstretched
// length then also loses radius * angle, and the tension leaving the first
// path point turns the drum back with the moment -T * radius about its axis.
#include <cmath>
#include <optional>
#include <sstream>

#include "elements/drum.hpp"
#include "elements/elements.hpp"
#include "elements/rope_path.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

constexpr int kMaxPath = 32;

class Rope : public ForceElement, public DrumDriven {
 public:
  std::vector<PointRef> path;
  std::vector<double> parts;
  std::vector<rope::Sheave> sheaves;  // one per path point (radius 0, no loss: a frictionless point)
  bool rounded = false, lossy = false;  // some sheave has a radius / a loss
  double v_run = 0.01;  // rope speed over a sheave that turns on its loss (tanh)
  double EA = 0, c = 0, length = 0;
  double floor = 0;  // min_length: the run stops when L reaches it
  const Motion* payout = nullptr;
  const DrumLink* drum = nullptr;  // set by a winch (attach_drum)

  // The state of one evaluation: the segments' ends and directions, the wraps, lengths and tensions.
  struct Eval {
    Vec3 A[kMaxPath], B[kMaxPath], e[kMaxPath];
    double theta[kMaxPath], s[kMaxPath], sd[kMaxPath], Ts[kMaxPath];
    double l = 0, ldot = 0, L = 0, elong = 0, T = 0;
  };

  // The segments' ends A, B (path points, or tangent points on sheaves with a radius) and the wraps.
  void geometry(const EvalContext& ctx, Vec3* x, Vec3* A, Vec3* B, double* theta) const {
    const int n = int(path.size());
    for (int i = 0; i < n; ++i) x[i] = ctx.position(path[i]);
    if (!rounded) {
      for (int j = 0; j + 1 < n; ++j) A[j] = x[j], B[j] = x[j + 1];
      for (int i = 0; i < n; ++i) theta[i] = 0;
      return;
    }
    Vec3 a[kMaxPath];
    for (int i = 0; i < n; ++i) a[i] = ctx.body(path[i].body).R * sheaves[i].axis;
    rope::wrap_sheaves(n, x, a, sheaves.data(), A, B, theta);
  }

  void evaluate(const EvalContext& ctx, Eval& ev) const {
    const int n = int(path.size());
    Vec3 x[kMaxPath], vA[kMaxPath], vB[kMaxPath];
    geometry(ctx, x, ev.A, ev.B, ev.theta);
    for (int j = 0; j + 1 < n; ++j)
      if (rounded) {  // the tangent points as material points (the run speeds; l' by rounded_rate)
        vA[j] = ctx.velocity_at(path[j].body, ev.A[j]), vB[j] = ctx.velocity_at(path[j + 1].body, ev.B[j]);
      } else {
        vA[j] = ctx.velocity(path[j]), vB[j] = ctx.velocity(path[j + 1]);
      }
    double l = 0, ldot = 0;
    for (int j = 0; j + 1 < n; ++j) {
      const Vec3 d = ev.B[j] - ev.A[j];
      ev.s[j] = d.norm();
      ev.e[j] = ev.s[j] > 1e-12 ? Vec3(d / ev.s[j]) : Vec3::Zero();
      ev.sd[j] = ev.e[j].dot(vB[j] - vA[j]);
      l += parts[j] * ev.s[j];
      ldot += parts[j] * ev.sd[j];
    }
    if (rounded) {
      for (int i = 1; i + 1 < n; ++i) l += sheaves[i].radius * ev.theta[i];
      ldot = rounded_rate(ctx, x);
    }
    ScalarSample p;
    if (payout) p = payout->scalar(ctx.t);
    double L = length + p.value, Ldot = p.rate;
    if (drum) L -= drum->radius * drum->angle(ctx), Ldot -= drum->radius * drum->speed(ctx);
    const double elong = l - L, elong_rate = ldot - Ldot;
    double T = 0;
    if (elong > 0 && L > 0) T = std::max(0.0, EA * elong / L + c * elong_rate);
    if (L <= 0 && l > 0) T = 0;  // fully hauled in: fault() stops the run before (min_length > 0)
    for (int j = 0; j + 1 < n; ++j) ev.Ts[j] = T;
    if (lossy && T > 0) segment_tensions(n, T, l, ev.e, ev.s, ev.sd, ev.theta, ev.Ts);
    ev.l = l, ev.ldot = ldot, ev.L = L, ev.elong = elong, ev.T = T;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const int n = int(path.size());
    Eval ev;
    evaluate(ctx, ev);
    for (int j = 0; j + 1 < n; ++j) {
      const Vec3 F = parts[j] * ev.Ts[j] * ev.e[j];  // pulls the segment's ends together
      loads.force_at(path[j].body, F, ev.A[j], ctx.body(path[j].body).r);
      loads.force_at(path[j + 1].body, -F, ev.B[j], ctx.body(path[j + 1].body).r);
    }
    // The rope leaves the drum tangentially: its pull at the first path point
    // (the drum's centre) plus the moment -T r about the drum's axis.
    if (drum) loads.moment(drum->drum, -ev.Ts[0] * drum->radius * drum->axis(ctx));
    const Vec3 F_last = -parts[n - 2] * ev.Ts[n - 2] * ev.e[n - 2];
    out[0] = F_last.x(), out[1] = F_last.y(), out[2] = F_last.z();
    out[3] = ev.T;
    out[4] = ev.elong;
    out[5] = ev.l;
    out[6] = ev.L;
    out[7] = ev.L > 0 ? EA / ev.L : 0;
    for (int j = 0; j + 1 < n; ++j) out[8 + j] = ev.Ts[j];
  }
  std::string attach_drum(const DrumLink* link) override {
    if (drum) return "rope '" + name + "' is already wound on the drum of '" + drum->owner->name + "'";
    if (parts[0] != 1)
      return "rope '" + name + "' leaves its first path point in " + std::to_string(parts[0]) +
             " falls: a drum pays out one (reeve the falls further along the path)";
    drum = link;
    return {};
  }
  double drum_tension(const EvalContext& ctx) const override {
    Eval ev;
    evaluate(ctx, ev);
    return ev.Ts[0];
  }
  // Tensions of lossy sheaves: the ratios over each sheave (rope_path.hpp),
  // scaled so that their mean over the rope's length, weighted by each
  // segment's share of l (arcs halved between the segments at a sheave), is
  // the elastic tension T (the elongation law; see docs/scene-format.md).
  void segment_tensions(int n, double T, double l, const Vec3* e, const double* s, const double* sd,
                        const double* theta, double* Ts) const {
    double g[kMaxPath];
    g[n - 2] = 1;
    double run = 0;  // speed of the rope over sheave i towards the first path point
    for (int i = n - 2; i >= 1; --i) {
      run -= parts[i] * sd[i];
      const rope::Sheave& sh = sheaves[i];
      const double wrap = sh.radius > 0 ? theta[i] : std::acos(std::clamp(e[i - 1].dot(e[i]), -1.0, 1.0));
      const double psi = sh.log_ratio + sh.mu * std::max(0.0, wrap);
      g[i - 1] = g[i] * std::exp(psi * std::tanh(run / v_run));
    }
    double mean = 0;
    for (int j = 0; j + 1 < n; ++j) {
      double w = parts[j] * s[j];
      if (j > 0) w += 0.5 * sheaves[j].radius * theta[j];
      if (j + 2 < n) w += 0.5 * sheaves[j + 1].radius * theta[j + 1];
      mean += w * g[j];
    }
    mean /= l;
    for (int j = 0; j + 1 < n; ++j) Ts[j] = T * g[j] / mean;
  }
  // l' over rounded sheaves: with a fleet angle the tangent point sits at the
  // sheave's edge in projection, where l is not stationary in it, so the
  // material-point rate of the segments misses r phi' (1 - cos f). Central
  // differences of l along the motion instead (centres moving with their
  // bodies, axes turning with them), over a displacement 1e-5 of the
  // smallest radius: error ~1e-10 of the speeds (truncation and rounding).
  double rounded_rate(const EvalContext& ctx, const Vec3* x) const {
    const int n = int(path.size());
    Vec3 v[kMaxPath], a[kMaxPath], w[kMaxPath];
    double vmax = 0, rmin = 1e300;
    for (int i = 0; i < n; ++i) {
      const BodyKin& k = ctx.body(path[i].body);
      v[i] = ctx.velocity(path[i]), a[i] = k.R * sheaves[i].axis, w[i] = k.w.cross(a[i]);
      if (sheaves[i].radius > 0) {
        rmin = std::min(rmin, sheaves[i].radius);
        vmax = std::max(vmax, w[i].norm() * sheaves[i].radius);
      }
      vmax = std::max(vmax, v[i].norm());
    }
    if (!(vmax > 0)) return 0;
    const double h = 1e-5 * rmin / vmax;
    double l[2];
    for (int side = 0; side < 2; ++side) {
      const double dt = side ? -h : h;
      Vec3 xs[kMaxPath], as[kMaxPath], A[kMaxPath], B[kMaxPath];
      double theta[kMaxPath];
      for (int i = 0; i < n; ++i) xs[i] = x[i] + dt * v[i], as[i] = a[i] + dt * w[i];
      rope::wrap_sheaves(n, xs, as, sheaves.data(), A, B, theta);
      l[side] = 0;
      for (int j = 0; j + 1 < n; ++j) l[side] += parts[j] * (B[j] - A[j]).norm();
      for (int i = 1; i + 1 < n; ++i) l[side] += sheaves[i].radius * theta[i];
    }
    return (l[0] - l[1]) / (2 * h);
  }
  // l in the initial geometry (the default length of a rope over sheaves with a radius).
  double initial_length(const ModelBuilder& bld) const {
    const int n = int(path.size());
    Vec3 x[kMaxPath], a[kMaxPath], A[kMaxPath], B[kMaxPath];
    double theta[kMaxPath], l = 0;
    for (int i = 0; i < n; ++i)
      x[i] = bld.initial_position(path[i]), a[i] = bld.initial_rotation(path[i].body) * sheaves[i].axis;
    rope::wrap_sheaves(n, x, a, sheaves.data(), A, B, theta);
    for (int j = 0; j + 1 < n; ++j) l += parts[j] * (B[j] - A[j]).norm();
    for (int i = 1; i + 1 < n; ++i) l += sheaves[i].radius * theta[i];
    return l;
  }
  double path_length(const EvalContext& ctx) const {
    double l = 0;
    if (!rounded) {
      for (std::size_t i = 0; i + 1 < path.size(); ++i)
        l += parts[i] * (ctx.position(path[i + 1]) - ctx.position(path[i])).norm();
      return l;
    }
    Vec3 x[kMaxPath], A[kMaxPath], B[kMaxPath];
    double theta[kMaxPath];
    geometry(ctx, x, A, B, theta);
    for (std::size_t j = 0; j + 1 < path.size(); ++j) l += parts[j] * (B[j] - A[j]).norm();
    for (std::size_t i = 1; i + 1 < path.size(); ++i) l += sheaves[i].radius * theta[i];
    return l;
  }
  int switch_count() const override { return 1; }
  void switches(const EvalContext& ctx, double* g) const override {  // taut / slack
    g[0] = path_length(ctx) - unstretched(ctx);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force of the rope on its last path point, world"},
            {"tension", 1, "N", "rope tension (>= 0) of the elongation law; equal in every fall over lossless sheaves, their length-weighted mean otherwise"},
            {"extension", 1, "m", "elongation l - L"},
            {"length", 1, "m", "stretched length l along the path, all falls"},
            {"unstretched_length", 1, "m", "L = length + payout(t)"},
            {"stiffness", 1, "N/m", "current EA/L"},
            {"segment_tension", int(std::max<std::size_t>(path.size(), 2) - 1), "N",
             "tension of each path segment, first to last (differs over lossy sheaves)", false, true}};
  }
  // Each segment with all the rope's stiffness EA/L, times parts^2 (n falls
  // in series with the load). The start-up advice: at L(0) = length + payout(0).
  std::vector<StiffnessEstimate> stiffness() const override { return springs(std::max(unstretched(0), floor)); }
  // During the run: at the current unstretched length (never below the floor).
  std::vector<StiffnessEstimate> stiffness_at(const EvalContext& ctx) const override {
    return springs(std::max(unstretched(ctx), floor));
  }
  std::string fault(const EvalContext& ctx) const override {
    const double L = unstretched(ctx);
    if (L > floor) return {};
    std::ostringstream m;
    m << "rope '" << name << "' hauled in to its floor at t = " << ctx.t << " s: unstretched length L = " << L
      << " m <= min_length = " << floor << " m (length " << length << " m + payout " << L - length
      << (drum ? " m wound off and on the drum" : " m") << "; EA/L grows without bound there)";
    return m.str();
  }
  double unstretched(double t) const { return length + (payout ? payout->scalar(t).value : 0.0); }
  double unstretched(const EvalContext& ctx) const {
    return unstretched(ctx.t) - (drum ? drum->radius * drum->angle(ctx) : 0.0);
  }
  std::vector<StiffnessEstimate> springs(double L) const {
    std::vector<StiffnessEstimate> s;
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      s.push_back({parts[i] * parts[i] * EA / L, parts[i] * parts[i] * c, path[i].body, path[i + 1].body});
    // The drum turning against the rope: EA/L r^2 about its axis.
    if (drum) s.push_back({EA / L * drum->radius * drum->radius, c * drum->radius * drum->radius, drum->frame,
                           drum->drum, true});
    return s;
  }
  std::vector<int> bodies() const override {
    std::vector<int> b;
    for (const auto& p : path) b.push_back(p.body);
    if (drum) b.push_back(drum->frame), b.push_back(drum->drum);
    return b;
  }
  // The VTK series: the path points (sheave centres), each segment with its tension.
  bool draw(const EvalContext& ctx, const double* out, ElementDrawing& d) const override {
    d.group = "ropes";
    for (const auto& p : path) d.points.push_back(ctx.position(p));
    d.segment_values.push_back({"tension", std::vector<double>(out + 8, out + 8 + path.size() - 1)});
    return true;
  }
};

const std::vector<ParamSpec>& sheave_params() {
  static const std::vector<ParamSpec> p = {
      param("point", PType::Point, "the sheave's centre").req(),
      param("radius", PType::Number, "sheave radius: the rope is tangent to it and wraps r theta").u("m").ge(0).def(0.0),
      param("efficiency", PType::Number, "T_low/T_high over the sheave while the rope runs").gt(0).le(1),
      param("friction", PType::Number, "capstan friction: T_high/T_low = exp(mu theta)").ge(0),
      param("axis", PType::Vec3, "sheave axis, sheave body frame; the rope runs counterclockwise about it; "
                                 "default: incoming x outgoing segment at the start")};
  return p;
}

// One path entry: a point, or a sheave {"point", "radius", "efficiency" | "friction", "axis"}.
std::optional<PointRef> path_entry(const ParamReader& r, ModelBuilder& bld, std::size_t i, bool end,
                                   rope::Sheave& sh, bool& axis_given) {
  const json& v = r.raw("path")[i];
  const std::string ptr = r.ptr("path") + "/" + std::to_string(i);
  if (!(v.is_object() && !v.contains("body"))) {  // a plain point: check its syntax as the reader would
    const std::string key = std::to_string(i);
    const std::vector<ParamSpec> spec = {param(key, PType::Point, "path point")};
    ParamReader w(json{{key, v}}, r.ptr("path"), spec, bld.parameters(), bld.diag(), "path");
    return w.valid() ? bld.point(v, ptr) : std::nullopt;
  }
  ParamReader s(v, ptr, sheave_params(), bld.parameters(), bld.diag(), "sheave");
  auto p = bld.point(s, "point");  // a dangling name is reported besides a bad key
  if (!s.valid()) return std::nullopt;
  sh.radius = s.number("radius");
  if (s.has("efficiency")) sh.log_ratio = -std::log(s.number("efficiency"));
  if (s.has("friction")) sh.mu = s.number("friction");
  if (s.has("efficiency") && s.has("friction"))
    s.error("friction", "a sheave's loss is an efficiency or a friction coefficient, not both", "both", "one of them");
  axis_given = s.has("axis");
  if (axis_given) {
    const Vec3 a = s.vec3("axis");
    if (a.norm() < 1e-12) s.error("axis", "axis has zero length", "[0, 0, 0]", "a non-zero direction");
    else sh.axis = a.normalized();
  }
  if (end && (sh.radius > 0 || sh.lossy()))
    s.error("", "the rope's ends are not sheaves: a radius or a loss needs an intermediate path point",
            short_dump(v), "a point, or a sheave between two others");
  return p;
}

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Rope>(r);
  const json& path = r.raw("path");
  if (!path.is_array() || path.size() < 2) {
    r.error("path", "a rope needs a path of at least 2 points", short_dump(path), "an array of 2 or more points");
    return;
  }
  if (path.size() > kMaxPath) {
    r.error("path", "too many path points", std::to_string(path.size()), "at most " + std::to_string(kMaxPath));
    return;
  }
  bool ok = true;
  std::vector<bool> axis_given(path.size(), false);
  e->sheaves.resize(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    bool given = false;
    auto p = path_entry(r, bld, i, i == 0 || i + 1 == path.size(), e->sheaves[i], given);
    axis_given[i] = given;
    ok = ok && p.has_value();
    if (p) e->path.push_back(*p);
  }
  if (!ok) return;
  const std::size_t nseg = path.size() - 1;
  e->parts = r.has("parts") ? r.numbers("parts") : std::vector<double>(nseg, 1.0);
  if (e->parts.size() != nseg) {
    r.error("parts", "one number of falls per path segment", std::to_string(e->parts.size()) + " values",
            std::to_string(nseg) + " values");
    return;
  }
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    rope::Sheave& sh = e->sheaves[i];
    if (!(sh.radius > 0) && !sh.lossy()) continue;
    e->rounded = e->rounded || sh.radius > 0;
    e->lossy = e->lossy || sh.lossy();
    const std::string ptr = r.ptr("path") + "/" + std::to_string(i);
    if (e->parts[i - 1] != 1 || e->parts[i] != 1)
      bld.diag().error(ptr, "a sheave with a radius or a loss takes single falls on both sides: reeve the falls "
                            "through the path, one point per sheave", "parts " + std::to_string(e->parts[i - 1]) +
                            " and " + std::to_string(e->parts[i]), "1 and 1");
    if (sh.radius > 0 && !axis_given[i]) {  // the sense of the initial turn
      const Vec3 x0 = bld.initial_position(e->path[i - 1]), x1 = bld.initial_position(e->path[i]),
                 x2 = bld.initial_position(e->path[i + 1]);
      const Vec3 a = (x1 - x0).cross(x2 - x1);
      if (a.norm() <= 1e-6 * (x1 - x0).norm() * (x2 - x1).norm())
        bld.diag().error(ptr, "the rope runs straight on or turns straight back at this sheave: give its 'axis'",
                         "", "an axis (the rope runs counterclockwise about it)");
      else
        sh.axis = bld.initial_rotation(e->path[i].body).transpose() * a.normalized();
    }
  }
  e->v_run = r.number("run_velocity");
  e->EA = r.number("EA");
  e->c = r.number("damping");
  if (r.has("length")) {
    e->length = r.number("length");
  } else if (!e->rounded) {  // default: taut but unstretched in the initial geometry
    for (std::size_t i = 0; i < nseg; ++i)
      e->length += e->parts[i] * (bld.initial_position(e->path[i + 1]) - bld.initial_position(e->path[i])).norm();
  } else {
    e->length = e->initial_length(bld);
  }
  if (!(e->length > 0))
    r.error(r.has("length") ? "length" : "path",
            r.has("length") ? "rope length must be positive" : "the initial path has zero length; give 'length'",
            std::to_string(e->length), "> 0");
  e->floor = r.has("min_length") ? r.number("min_length") : 1e-3 * e->length;
  if (e->length > 0 && !(e->floor < e->length))
    r.error("min_length", "the floor must lie below the rope's length", std::to_string(e->floor),
            "< length = " + std::to_string(e->length));
  if (r.has("payout")) e->payout = bld.motion(r.str("payout"), r.ptr("payout"), false);
  bld.add_force(std::move(e));
}

}  // namespace

void register_rope(Registry& reg) {
  TypeInfo t;
  t.name = "rope";
  t.category = Category::Force;
  t.summary = "tension-only rope over sheaves (points, or with a radius and a loss); stiffness EA/L from the current "
              "unstretched length";
  t.params = {param("path", PType::Any, "points the rope runs through, first (the winch) to last (the dead end); "
                    "an intermediate one may be a sheave {\"point\", \"radius\", \"efficiency\" or \"friction\", "
                    "\"axis\"} (scene-format.md)").req(),
              param("EA", PType::Number, "axial stiffness E*A").u("N").gt(0).req(),
              param("damping", PType::Number, "damping on the elongation rate").u("N s/m").ge(0).def(0.0),
              param("length", PType::Number, "unstretched length at payout 0; default: initial path length").u("m").gt(0),
              param("payout", PType::MotionName, "scalar motion added to length (m; negative hauls in)"),
              param("min_length", PType::Number, "floor of the unstretched length: the run stops (exit 3) when "
                    "length + payout reaches it; default length / 1000").u("m").gt(0),
              param("parts", PType::Numbers, "falls per path segment (reeving); default 1 each").ge(1),
              param("run_velocity", PType::Number, "rope speed over a lossy sheave at which its loss reaches "
                    "tanh(1) = 76 % (smooth change of the running direction)").u("m/s").gt(0).def(0.01)};
  t.outputs = Rope().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
