// `line` assembly: the rigid finite element method for slender structures.
// N rigid elements of length l = L/N joined by N-1 six-DOF spring-damping
// elements (SDEs) at their common ends: axial EA/l, shear kappa G A/l,
// bending EI/l about the element's y and z axes, torsion GJ/l, measured from
// the straight line (the relative rotation vector of neighbouring elements).
// Each element carries a Morison cylinder (drag, inertia, added mass,
// buoyancy of its wet part) and, with seabed_contact, seabed points at its
// ends. Ends are free or joined (spherical, fixed) to a body, or the last
// end is paid out through a guide (guide.hpp) or wound on a reel
// (reel_winding.hpp). With section.plasticity the
// bending moment of each SDE comes from the pipe wall's fibres, elastic-plastic
// with kinematic hardening (pipe_plasticity.hpp); their plastic strains are
// the line's history variables.
#include <cmath>
#include <sstream>

#include "elements/sde.hpp"
#include "engine/model_builder.hpp"
#include "modules/line/catenary.hpp"
#include "modules/line/guide.hpp"
#include "modules/line/line_common.hpp"
#include "modules/line/reel_winding.hpp"
#include "modules/line/section.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

class Line : public ForceElement {
 public:
  std::vector<int> elems;  // body index of each element
  double l = 1;            // element length
  double K[6] = {}, C[6] = {};  // SDE stiffness / damping: x (axial), y, z (shear), rx (torsion), ry, rz
  LineSection sec;
  bool seabed = false;
  double z_bed = -INFINITY;  // the height at which the axis touches (seabed plus seabed_offset)

  double rho_g = 0, water_level = 0;  // hydrostatic pressure below the still water level
  int outboard = 0, stored = 0;       // elements outside the guide at the start, and held in it
  double spacing = 1;                 // of stored elements (guide.hpp)
  Payout payout;
  bool on_reel = false;  // the stored elements are wound on a reel, not held in a guide
  ReelWinding reel;
  int reel_history() const { return on_reel ? ReelWinding::kHistory : 0; }  // the reel's turn, before the fibres

  // The element in the guide (or the first still on the reel); -1 without either.
  int in_guide(const EvalContext& ctx) const {
    if (stored == 0) return -1;
    if (on_reel) return outboard + reel.released(ctx);
    const int released = guide_released(payout.at(ctx.t).value, l, spacing);
    return outboard + std::min(released, stored - 1);
  }

  int sdes() const { return int(elems.size()) - 1; }
  // Paid out past the stored pipe (guide.hpp): the run stops.
  std::string fault(const EvalContext& ctx) const override {
    if (on_reel) return reel.fault(ctx, name);
    return stored ? guide_overrun(name, payout, stored, l, spacing, ctx.t) : std::string();
  }

  // The plastic strains of SDE k's fibres as last committed (a virgin pipe
  // where the context carries no history: drawing, a bare evaluation).
  const double* committed(const EvalContext& ctx, int k) const {
    return ctx.history ? ctx.history + history_offset + reel_history() + k * sec.plasticity.fibres() : zeros.data();
  }
  // The SDE's bending moment (on element j, element i's axes: y, z) and its
  // derivative by theta: elastic -K theta, or the fibres' -m(theta / l).
  void bending(const EvalContext& ctx, int k, const SdeMeasure& m, Vec3& M, Eigen::Matrix2d& dM, double& smax,
               double* ep_new = nullptr) const {
    if (!sec.plastic) {
      for (int q = 1; q < 3; ++q) M[q] = -K[3 + q] * m.theta[q];
      dM << -K[4], 0, 0, -K[5];
      smax = 0;  // apply() takes it from the whole moment, the viscous part included
      return;
    }
    Eigen::Vector2d ms;
    sec.plasticity.evaluate(Eigen::Vector2d(m.theta.y(), m.theta.z()) / l, committed(ctx, k), ms, dM, ep_new, smax);
    M.y() = -ms[0], M.z() = -ms[1];
    dM /= -l;
  }
  // History: the reel's angle (on a reel), then the plastic strain of every
  // fibre of every SDE (none when elastic).
  int history_size() const override { return reel_history() + (sec.plastic ? sdes() * sec.plasticity.fibres() : 0); }
  void init_history(const EvalContext& ctx, double* h) const override {
    std::fill(h, h + history_size(), 0.0);
    if (on_reel) reel.init(ctx, h);
  }
  void commit(const EvalContext& ctx, double* h) const override {
    if (on_reel) reel.commit(ctx, h);
    if (!sec.plastic) return;
    h += reel_history();
    for (int k = 0; k < sdes(); ++k) {
      const PointRef pa{elems[k], Vec3(0.5 * l, 0, 0)}, pb{elems[k + 1], Vec3(-0.5 * l, 0, 0)};
      Vec3 M;
      Eigen::Matrix2d dM;
      double smax;
      bending(ctx, k, sde_measure(ctx, pa, pb, Quat::Identity()), M, dM, smax, h + k * sec.plasticity.fibres());
    }
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const int n = sdes();
    double* tension = out;
    double* bending_out = out + n;
    double* curvature = out + 2 * n;
    double* torque = out + 3 * n;
    double* vm = out + 4 * n;
    double* kappa_p = out + 5 * n;  // with plasticity only
    double td_s = -1;
    Vec3 td_x = Vec3::Zero();
    const int g = in_guide(ctx);
    Vec3 guide_force = Vec3::Zero();
    for (int k = 0; k < n; ++k) {
      const int i = elems[k], j = elems[k + 1];
      const PointRef pa{i, Vec3(0.5 * l, 0, 0)}, pb{j, Vec3(-0.5 * l, 0, 0)};
      const SdeMeasure m = sde_measure(ctx, pa, pb, Quat::Identity());  // unstressed when straight
      Vec3 F, M;  // on element j, element i's axes
      Eigen::Matrix2d dM;
      double smax;
      bending(ctx, k, m, M, dM, smax);
      if (sec.plastic)  // kappa - m / EI: what stays when the joint unloads elastically
        kappa_p[k] = std::hypot(m.theta.y() / l + M.y() / sec.EIy, m.theta.z() / l + M.z() / sec.EIz);
      M.x() = -K[3] * m.theta.x();
      for (int q = 0; q < 3; ++q) {
        F[q] = -K[q] * m.d[q] - C[q] * m.ddot[q];
        M[q] -= C[3 + q] * m.wrel[q];
      }
      Vec3 Fw, Mw;
      apply_sde(ctx, loads, pa, pb, m, F, M, Fw, Mw);
      if (k == g - 1) guide_force = Fw;
      tension[k] = -F.x();
      bending_out[k] = std::hypot(M.y(), M.z());
      curvature[k] = std::hypot(m.theta.y(), m.theta.z()) / l;
      torque[k] = -M.x();
      const Vec3 node = 0.5 * (m.x1 + m.x2);
      const double sb = sec.plastic ? smax : (sec.pipe ? bending_out[k] * sec.outer_radius / sec.second_moment : 0.0);
      vm[k] = pipe_von_mises(sec, tension[k], sb, torque[k], node.z(), rho_g, water_level);
      if (seabed && node.z() <= z_bed) td_s = (k + 1) * l, td_x = node;
    }
    double* rest = out + (sec.plastic ? 6 : 5) * n;
    // Pay-out: chi, elements outside the guide, and the load of the outboard
    // pipe on the element in the guide (the SDE just outside S).
    rest[4] = on_reel ? reel.link.radius * reel.turn(ctx) : stored ? payout.at(ctx.t).value : 0.0;
    rest[5] = g < 0 ? double(elems.size()) : double(g);
    for (int q = 0; q < 4; ++q) rest[6 + q] = 0;
    if (g > 0) {
      for (int q = 0; q < 3; ++q) rest[6 + q] = guide_force[q];
      rest[9] = tension[g - 1];
    }
    if (seabed) {  // the end nodes count too
      const Vec3 first = ctx.position({elems.front(), Vec3(-0.5 * l, 0, 0)});
      const Vec3 last = ctx.position({elems.back(), Vec3(0.5 * l, 0, 0)});
      if (td_s < 0 && first.z() <= z_bed) td_s = 0, td_x = first;
      if (last.z() <= z_bed) td_s = (n + 1) * l, td_x = last;
    }
    rest[0] = td_s;
    for (int q = 0; q < 3; ++q) rest[1 + q] = td_x[q];
  }

  // Exact: every SDE's law is linear in its measure (sde_jacobian), but
  // for plastic bending, whose rows take the fibres' consistent tangent (the
  // derivative of the return mapping from the committed state, so Newton
  // converges quadratically on a yielding pipe). The line's other loads are
  // separate elements (Morison, seabed).
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    Mat6 Kx = Mat6::Zero(), Cv = Mat6::Zero();
    for (int q = 0; q < 6; ++q) Kx(q, q) = -K[q], Cv(q, q) = -C[q];
    for (int k = 0; k < sdes(); ++k) {
      const PointRef pa{elems[k], Vec3(0.5 * l, 0, 0)}, pb{elems[k + 1], Vec3(-0.5 * l, 0, 0)};
      const SdeMeasure m = sde_measure(ctx, pa, pb, Quat::Identity());
      Vec3 F, M;
      Eigen::Matrix2d dM;
      double smax;
      bending(ctx, k, m, M, dM, smax);
      Kx.block<2, 2>(4, 4) = dM;
      M.x() = -K[3] * m.theta.x();
      for (int q = 0; q < 3; ++q) {
        F[q] = -K[q] * m.d[q] - C[q] * m.ddot[q];
        M[q] -= C[3 + q] * m.wrel[q];
      }
      sde_jacobian(ctx, pa, pb, m, F, M, Kx, Cv, sink);
    }
  }
  bool documenting = false;  // channels(): every channel a line may have (the type's reference)
  std::vector<double> zeros;  // committed plastic strains of a virgin SDE
  std::vector<ChannelSpec> channels() const override {
    const int n = std::max(sdes(), 0);
    std::vector<ChannelSpec> c = {{"tension", n, "N", "effective tension at each element joint (arc length (k+1) l)", true},
            {"bending_moment", n, "N m", "bending moment magnitude at each joint", true},
            {"curvature", n, "1/m", "curvature at each joint", true},
            {"torque", n, "N m", "torsional moment at each joint", true},
            {"von_mises", n, "Pa", "HMH stress at the outer fibre: wall tension, bending, hoop stress of the pressures, torsion (pipe sections; else 0); "
             "with plasticity the bending stress is the largest fibre stress", true}};
    if (sec.plastic || documenting)
      c.push_back({"plastic_curvature", n, "1/m", "with section.plasticity: plastic curvature |kappa - m / EI| at each joint "
                   "(the curvature left after elastic unloading)", true});
    c.insert(c.end(), {
            {"touchdown_arc_length", 1, "m", "arc length from the first end of the seabed contact nearest the last end (-1: none)"},
            {"touchdown_position", 3, "m", "position of that point"},
            {"paid_out", 1, "m", "pay-out through the guide: paid-out length chi; on a reel: the winding radius "
             "times the reel's turn (0 without either)"},
            {"elements_out", 1, "", "elements outside the guide or off the reel (all N without either)"},
            {"guide_force", 3, "N", "force of the outboard line on the element in the guide at S (on a reel: the "
             "first element still on it), world (0 without either)"},
            {"guide_tension", 1, "N", "effective tension at S, just outside the guide (on a reel: at the take-off "
             "point; 0 without either)"}});
    return c;
  }
  std::vector<int> bodies() const override { return elems; }
  // Each rigid element is one segment of the axis, from its first end to its last.
  std::vector<AxisSegment> axis_segments() const override {
    std::vector<AxisSegment> s;
    for (int e : elems) s.push_back({{e, Vec3(-0.5 * l, 0, 0)}, {e, Vec3(0.5 * l, 0, 0)}});
    return s;
  }
  double axis_radius() const override { return 0.5 * sec.diameter; }
  std::vector<std::vector<int>> coupled_bodies() const override {  // each SDE joins two neighbours
    std::vector<std::vector<int>> g;
    for (int k = 0; k + 1 < int(elems.size()); ++k) g.push_back({elems[k], elems[k + 1]});
    if (g.empty()) g.push_back(elems);
    return g;
  }
  std::vector<double> range_abscissa() const override {  // arc length of each joint
    std::vector<double> s;
    for (int k = 0; k < sdes(); ++k) s.push_back((k + 1) * l);
    return s;
  }
  // The VTK series: the N + 1 nodes (the ends and the joints), the values
  // at the joints; the end nodes carry those of the nearest joint.
  bool draw(const EvalContext& ctx, const double* out, ElementDrawing& d) const override {
    d.group = "lines";
    d.covers_bodies = true;
    const int n = sdes();
    d.points.push_back(ctx.position({elems.front(), Vec3(-0.5 * l, 0, 0)}));
    for (int k = 0; k < n; ++k)
      d.points.push_back(0.5 * (ctx.position({elems[k], Vec3(0.5 * l, 0, 0)}) +
                                ctx.position({elems[k + 1], Vec3(-0.5 * l, 0, 0)})));
    d.points.push_back(ctx.position({elems.back(), Vec3(0.5 * l, 0, 0)}));
    const char* names[] = {"tension", "bending_moment", "curvature", "torque", "von_mises", "plastic_curvature"};
    for (int q = 0; q < (sec.plastic ? 6 : 5); ++q) {
      std::vector<double> v(n + 2, NAN);
      for (int k = 0; k < n; ++k) v[k + 1] = out[q * n + k];
      if (n > 0) v.front() = v[1], v.back() = v[n];
      d.point_values.push_back({names[q], std::move(v)});
    }
    std::vector<double> s(n + 2);
    for (int k = 0; k <= n + 1; ++k) s[k] = k * l;
    d.point_values.push_back({"arc_length", std::move(s)});
    return true;
  }
  std::vector<StiffnessEstimate> stiffness() const override {
    std::vector<StiffnessEstimate> s;
    for (int k = 0; k + 1 < int(elems.size()); ++k) {
      s.push_back({K[0], C[0], elems[k], elems[k + 1], false});
      s.push_back({std::max(K[4], K[5]), std::max(C[4], C[5]), elems[k], elems[k + 1], true});
    }
    return s;
  }
};

// The pay-out guide of a line (guide.hpp), in the guide body's frame.
struct GuideSetup {
  int stored = 0;            // elements held in the guide at the start
  int body = 0;              // the body that carries the guide
  Payout payout;
  Vec3 S = Vec3::Zero();     // guide point, body frame
  Vec3 out = Vec3::UnitX();  // guide axis out of the guide, world at the start
  Vec3 S_world = Vec3::Zero();
  double pretension = 0;     // T0 [N]
  std::string pointer;
};

GuideSetup setup_guide(const ParamReader& r, const ParamReader& ends, ModelBuilder& b, const std::vector<Vec3>& nodes,
                       double l) {
  const ParamReader p = r.sub("payout");
  GuideSetup g;
  g.pointer = p.pointer();
  if (ends.sub("last").str("joint") != "free")
    ends.sub("last").error("joint", "the last end of a line paid out through a guide is held by the guide",
                           "\"" + ends.sub("last").str("joint") + "\"", "no joint at the last end (\"free\")");
  if (p.has("speed") == p.has("motion")) {
    p.error("", "give the pay-out as 'speed' or as a 'motion', one of them", "", "\"speed\": m/s or \"motion\": NAME");
    return g;
  }
  if (p.has("motion")) g.payout.motion = b.motion(p.str("motion"), p.ptr("motion"), false);
  else g.payout.speed = p.number("speed"), g.payout.ramp = p.number("ramp");
  if (p.has("ramp") && p.has("motion")) p.error("ramp", "a ramp goes with 'speed'; a motion gives chi(t) itself");
  g.body = b.body(p.str("body"), p.ptr("body"));
  const Mat3 R = b.initial_rotation(g.body);
  const Vec3 r0 = b.initial_position({g.body, Vec3::Zero()});
  const Vec3 end = nodes.back(), along = nodes[nodes.size() - 2] - end;
  g.out = p.has("direction") ? Vec3(R * p.vec3("direction")) : along;
  if (g.out.norm() < 1e-12) {
    p.error("direction", "the guide's direction has zero length", "[0, 0, 0]", "the way the line leaves the guide");
    return g;
  }
  g.out.normalize();
  if (g.out.dot(along.normalized()) <= 0) {
    p.error("direction", "the guide points back along the line: the stored pipe would lie on the line outside",
            "", "the way the line leaves the guide, towards its first end");
    return g;
  }
  const Vec3 S = p.has("point") ? Vec3(r0 + R * p.vec3("point")) : end;
  if ((S - end).norm() > 1e-6 * std::max(1.0, l)) {
    p.error("point", "the guide point S must be where the line's last end starts", "", "the point 'to' (or the path's end)");
    return g;
  }
  g.S = R.transpose() * (S - r0);
  g.S_world = S;
  g.pretension = p.number("pretension");
  g.stored = p.integer("stored");
  return g;
}

// Constraint `NAME.guide.J` that holds stored element j in the guide until it has left it.
void add_guide_hold(ModelBuilder& b, const GuideSetup& g, const std::string& name, int j, int elem, double l,
                    double spacing) {
  auto h = std::make_unique<GuideHold>();
  h->name = name + ".guide." + std::to_string(j);
  h->type = "guide";
  h->pointer = g.pointer;
  h->body1 = g.body, h->body2 = elem;
  h->payout = g.payout;
  h->j = j, h->l = l, h->last = j + 1 == g.stored;
  h->spacing = spacing;
  h->S = g.S;
  const Vec3 z0 = std::abs(g.out.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  Mat3 W;  // guide axes, world at the start: x out of the guide
  W.col(0) = g.out;
  W.col(2) = (z0 - z0.dot(g.out) * g.out).normalized();
  W.col(1) = W.col(2).cross(W.col(0));
  h->A = b.initial_rotation(g.body).transpose() * W;
  h->F2 = b.initial_rotation(elem).transpose() * W;
  b.add_constraint(std::move(h));
}

void build(const ParamReader& r, ModelBuilder& b) {
  const std::string name = r.str("name");
  const int N = r.integer("elements");
  const LineSection sec = read_section(r.sub("section"));
  if (sec.mass_per_length <= 0 || N < 1) return;
  const Environment& env = b.environment();
  // Initial geometry: nodes along a straight line, a path or a catenary.
  std::vector<Vec3> path;
  double geo = 0;
  if (!read_polyline(r, path, geo)) return;
  const double L = r.has("length") ? r.number("length") : geo;
  std::string shape = r.str("shape");
  const double z_bed = r.flag("seabed_contact") && std::isfinite(env.water_depth)
                           ? env.seabed_z() + r.number("seabed_offset") : -INFINITY;
  std::vector<Vec3> nodes;
  // "auto": a line longer than the chord between `from` and `to` starts as
  // the catenary, not straight. Laid straight, a slack line is compressed
  // along the chord by its slack: an equilibrium, but an unstable one, which
  // Newton finds at once (a 600 m pipe between ends 579 m apart: 19 MN at
  // the ends instead of 79 kN), and a dynamic run starts from a jolt.
  // A `fixed` end is clamped in the frame its element starts in, so there
  // the start shape is part of the model: auto keeps such a line straight.
  const ParamReader end_spec = r.sub("ends");
  const bool clamped = end_spec.sub("first").str("joint") == "fixed" || end_spec.sub("last").str("joint") == "fixed";
  if (shape == "auto") {
    const bool slack = !r.has("path") && L > geo * (1 + 1e-9) && !clamped;
    shape = "straight";
    if (!r.has("path") && L > geo * (1 + 1e-9) && clamped)
      b.model().notes.push_back("line '" + name + "': slack, with a fixed (clamped) end whose frame is the element's start: "
                                "it starts straight and compressed (give \"shape\": \"catenary\" to clamp it along "
                                "the catenary), and a static stage must buckle it");
    if (slack) {
      nodes = catenary_nodes(path.front(), path.back(), L, N, z_bed);
      std::ostringstream note;
      note << "line '" << name << "': " << L << " m between ends " << geo << " m apart is slack: ";
      if (!nodes.empty() && (nodes.back() - nodes.front()).norm() > 0) {
        shape = "catenary";
        note << "it starts as the catenary through its ends (\"shape\": \"straight\" to start it straight)";
      } else {
        note << "no catenary start exists (more line than span plus drop on the seabed); it starts straight and "
                "compressed, and a static stage must buckle it (see its stability report)";
      }
      b.model().notes.push_back(note.str());
    }
  }
  if (shape == "catenary") {
    if (r.has("path")) r.error("shape", "a catenary is set by 'from' and 'to', not a path");
    if (nodes.empty()) nodes = catenary_nodes(path.front(), path.back(), L, N, z_bed);
    if (nodes.empty()) {
      r.error("shape", "no catenary start exists for these ends and length", "\"catenary\"",
              "a line no longer than its horizontal span plus drop that does not pass below the seabed; or a 'path'");
      return;
    }
  } else {
    nodes = resample(path, N);
  }
  // A slack line laid straight on request starts compressed: an unstable
  // equilibrium. Its catenary is offered to the static solver as another
  // start (Model::static_starts), tried when the straight one is unstable.
  std::vector<Vec3> restart;
  if (shape == "straight" && !r.has("path") && L > geo * (1 + 1e-9) && !clamped)
    restart = catenary_nodes(path.front(), path.back(), L, N, z_bed);
  // Nodes resting on the seabed start at their static penetration w / k, not
  // on the kink of the contact law (where a Newton step would see no stiffness).
  if (r.flag("seabed_contact") && std::isfinite(env.water_depth) && env.seabed.stiffness > 0) {
    const double g = b.model().gravity.norm();
    const double w = (sec.mass_per_length - (r.flag("buoyancy") ? env.water_density * sec.outer_area() : 0.0)) * g;
    const double zc = env.seabed_z() + r.number("seabed_offset");
    if (w > 0)
      for (std::vector<Vec3>* set : {&nodes, &restart})
        for (Vec3& x : *set)
          if (x.z() <= zc + 1e-9 * L) x.z() = zc - w / env.seabed.stiffness;
  }
  const double l = L / N, m = sec.mass_per_length * l;
  const ParamReader ends = r.sub("ends");
  const GuideSetup guide = r.has("payout") ? setup_guide(r, ends, b, nodes, l) : GuideSetup{};
  if (r.has("payout") && guide.stored == 0) return;  // reported
  for (int j = 0; j < guide.stored; ++j) nodes.push_back(nodes[N] + guide.out * (-(j + 1) * l));
  const ReelSetup reel = r.has("reel") ? setup_reel(r, ends, b, nodes, frame_along(nodes[N] - nodes[N - 1]), l)
                                       : ReelSetup{};
  if (r.has("reel") && !reel.ok) return;  // reported
  nodes.insert(nodes.end(), reel.nodes.begin(), reel.nodes.end());
  const int stored = reel.ok ? reel.winding.stored : guide.stored;
  const int total = N + stored;
  auto line = std::make_unique<Line>();
  line->name = name;
  line->type = "line";
  line->pointer = r.pointer();
  line->l = l;
  line->sec = sec;
  line->zeros.assign(sec.plastic ? sec.plasticity.fibres() : 0, 0.0);
  line->outboard = N;
  line->stored = stored;
  line->payout = guide.payout;
  line->on_reel = reel.ok;
  line->reel = reel.winding;
  line->reel.link.owner = line.get();
  line->spacing = l * (1 + guide.pretension / sec.EA);
  line->rho_g = env.water_density * b.model().gravity.norm();
  line->water_level = env.water_level;
  const double EI = std::max(sec.EIy, sec.EIz);
  const double k[6] = {sec.EA / l, sec.GA / l, sec.GA / l, sec.GJ / l, sec.EIy / l, sec.EIz / l};
  const ParamReader damp = r.sub("damping");
  if (damp.has("ratio") && damp.has("time_constant"))
    damp.error("", "give ratio or time_constant, not both");
  const double Ip = m * sec.polar_radius2, It = m * l * l / 12 + 0.5 * Ip;
  for (int q = 0; q < 6; ++q) {
    line->K[q] = k[q];
    if (damp.has("time_constant")) line->C[q] = damp.number("time_constant") * k[q];
    // Two equal elements on one SDE: the reduced mass (inertia) is half of one.
    else if (damp.has("ratio")) line->C[q] = 2 * damp.number("ratio") * std::sqrt(k[q] * 0.5 * (q < 3 ? m : q == 3 ? Ip : It));
  }
  (void)EI;
  for (int i = 0; i < total; ++i) {
    BodyDef body;
    body.name = name + "." + std::to_string(i);
    body.type = "rigid";
    body.pointer = r.pointer();
    body.kind = BodyKind::Rigid;
    body.mass = m;
    body.inertia = Vec3(Ip, It, It).asDiagonal();
    body.inertia_inv = body.inertia.inverse();
    body.position = 0.5 * (nodes[i] + nodes[i + 1]);
    if (i >= N && !reel.ok) body.position = guide.S_world - guide.out * (0.5 * l + (i - N) * line->spacing);  // stretched by T0
    body.orientation = i >= N && reel.ok ? reel.frames[i - N] : frame_along(nodes[i + 1] - nodes[i]);
    line->elems.push_back(int(b.model().bodies.size()));
    b.add_body(std::move(body));
  }
  if (restart.size() == std::size_t(N + 1)) {
    StaticStart start;
    start.source = "line '" + name + "': its catenary";
    for (int i = 0; i < N; ++i) {
      start.bodies.push_back(line->elems[i]);
      start.positions.push_back(0.5 * (restart[i] + restart[i + 1]));
      start.orientations.push_back(frame_along(restart[i + 1] - restart[i]));
    }
    b.model().static_starts.push_back(std::move(start));
  }
  auto& index = b.model().body_index;
  index[name + ".first"] = line->elems.front();
  index[name + ".last"] = line->elems.back();
  // Fluid loads and seabed on every element.
  const bool seabed = read_seabed_contact(r, env, line->z_bed);
  line->seabed = seabed;
  for (int i = 0; i < total; ++i) {
    const int e = line->elems[i];
    const Vec3 end0(-0.5 * l, 0, 0), end1(0.5 * l, 0, 0);
    b.add_force(make_morison(piece_morison(r, b.model().gravity, env, sec, e, end0, end1), name + ".hydro." + std::to_string(i)));
    if (seabed) b.add_force(make_seabed(piece_seabed(r, env, e, {end0, end1}, 0.5 * l), name + ".seabed." + std::to_string(i)));
  }
  const int first = line->elems.front(), last = line->elems.back();
  for (int j = 0; j < guide.stored; ++j) add_guide_hold(b, guide, name, j, line->elems[N + j], l, line->spacing);
  if (reel.ok)
    add_reel_holds(b, reel, &line->reel, name, std::vector<int>(line->elems.begin() + N, line->elems.end()));
  b.add_force(std::move(line));
  add_end(ends.sub("first"), b, name + ".end_first", first, Vec3(-0.5 * l, 0, 0), nodes.front());
  add_end(ends.sub("last"), b, name + ".end_last", last, Vec3(0.5 * l, 0, 0), nodes.back());
}

}  // namespace

void register_line(Registry& reg) {
  TypeInfo t;
  t.name = "line";
  t.category = Category::Assembly;
  t.summary = "a pipeline, riser, rope or boom as N rigid finite elements joined by 6-DOF spring-damping "
              "elements, with Morison loads, buoyancy and seabed contact on every element";
  t.params = {
      param("elements", PType::Integer, "number of rigid finite elements N (bodies NAME.0 ... NAME.N-1)").ge(1).le(100000).req(),
      param("from", PType::Vec3, "initial position of the first end").u("m"),
      param("to", PType::Vec3, "initial position of the last end").u("m"),
      param("path", PType::Vec3List, "initial geometry as a polyline (instead of from/to)").u("m"),
      param("shape", PType::Choice, "between from and to: straight, a catenary (resting on the seabed where it reaches it), "
            "or auto: the catenary when the line is longer than the chord (slack), else straight").one_of({"auto", "straight", "catenary"}).def("auto"),
      param("length", PType::Number, "unstretched length; default the initial geometry's").u("m").gt(0),
      param("section", PType::Object, "pipe geometry and material, or direct properties").with(section_params()).req(),
      param("hydro", PType::Object, "Morison coefficients of every element").with(hydro_fields()),
      param("buoyancy", PType::Bool, "buoyancy of the wet part of every element").def(true),
      param("seabed_contact", PType::Bool, "contact of the element ends with the environment's seabed").def(false),
      param("seabed_offset", PType::Number, "the axis touches when this close above the seabed (0: the axis rests on it)").u("m").ge(0).def(0.0),
      param("damping", PType::Object, "structural damping of the SDEs").with({
          param("ratio", PType::Number, "fraction of critical of each SDE on its element's mass").ge(0),
          param("time_constant", PType::Number, "stiffness-proportional: c = time_constant * k").u("s").ge(0)}),
      param("ends", PType::Object, "end conditions").with({
          param("first", PType::Object, "the first end").with(end_fields()),
          param("last", PType::Object, "the last end").with(end_fields())}),
      param("payout", PType::Object, "pay-out of the last end through a guide (seed eqs. 9.79-9.86): extra elements "
            "stored behind S leave the guide one after another").with({
          param("body", PType::BodyName, "the body that carries the guide (the vessel)").def("ground"),
          param("point", PType::Vec3, "guide point S, body frame; default (and it must be) where the last end starts").u("m"),
          param("direction", PType::Vec3, "guide axis, body frame, the way the line leaves the guide; default along "
                "the line at its last end"),
          param("stored", PType::Integer, "elements held in the guide behind S at the start (bodies NAME.N ...)")
              .ge(1).le(100000).req(),
          param("speed", PType::Number, "constant pay-out speed: chi = speed * t").u("m/s"),
          param("ramp", PType::Number, "with speed: the speed fades in over this time (C2), so the line is not "
                "jerked from rest; chi = speed * (t - ramp/2) after it").u("s").ge(0).def(0.0),
          param("motion", PType::MotionName, "scalar motion giving the paid-out length chi(t)").u("m"),
          param("pretension", PType::Number, "tension T0 the stored pipe carries (its elements are spaced l (1 + T0/EA)), "
                "so that the SDE behind S takes it over when an element lets go; e.g. the static tension at S")
              .u("N").ge(0).def(0.0)}),
      param("reel", PType::Object, "the last end wound on a reel (seed 9.3.3): stored elements lie on the reel as "
            "chords of the winding circle, held by the reel until its turn unwinds them").with(reel_fields())};
  Line doc;
  doc.documenting = true;
  t.outputs = doc.channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
