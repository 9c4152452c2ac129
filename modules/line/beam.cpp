// `beam` assembly: a slender structure of classical finite elements, N
// corotational 3-D Euler-Bernoulli beam elements (beam_element.hpp: Battini
// & Pacoste 2002, Crisfield 1990) between N + 1 six-DOF node bodies, for the
// seed's stinger (9.3.2: a curved ramp of variable section, modelled by the
// classical finite element method). Stress-free in its initial geometry (a
// curved path gives a curved beam), at the unstressed element length
// length / N. Fluid loads (Morison cylinders, buoyancy) on each node for its
// tributary half elements, seabed contact at the nodes, ends as `line`'s.
//
// Mass: lumped at the nodes. The node bodies are the engine's rigid bodies,
// whose mass matrix is block diagonal (DESIGN.md 1: explicit solvers invert
// it body by body, the Schur complement of the joints stays small); a
// consistent mass would couple neighbouring nodes. Each node takes half of
// each element next to it, with the rotary inertia of those halves as rigid
// pieces about the node: m_h (l^2/12 + r_p^2/2) across and m_h r_p^2 about
// the axis (r_p^2: the section's axial moment of inertia per mass). This
// keeps the rotational inertia positive (the explicit solvers need it) and
// changes the frequencies by O(l^2), the order of the lumping error itself
// (verified: tests/test_beam.cpp, docs/verification.md).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/model_builder.hpp"
#include "modules/line/beam_element.hpp"
#include "modules/line/line_common.hpp"
#include "modules/line/section.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

class Beam : public ForceElement {
 public:
  std::vector<int> nodes;               // body of each node
  std::vector<BeamElementData> el;      // per element
  std::vector<LineSection> sec;         // per element
  double l0 = 1;                        // unstressed element length
  bool seabed = false;
  double z_bed = -INFINITY;
  double rho_g = 0, water_level = 0;

  int n() const { return int(el.size()); }

  Vec12 velocities(const BodyKin& a, const BodyKin& b) const {
    Vec12 u;
    u << a.v, a.w, b.v, b.w;
    return u;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const int N = n(), P = N + 1;
    double* tension = out;
    double* bending = out + P;
    double* curvature = out + 2 * P;
    double* torque = out + 3 * P;
    double* vm = out + 4 * P;
    for (int q = 0; q < 4 * P; ++q) out[q] = 0;
    for (int k = 0; k < P; ++k) vm[k] = 0;
    Vec3 prev_M = Vec3::Zero(), prev_t = Vec3::Zero();  // element k-1 at its last node
    double prev_N = 0, prev_kappa = 0;
    for (int k = 0; k < N; ++k) {
      const BodyKin& a = ctx.body(nodes[k]);
      const BodyKin& b = ctx.body(nodes[k + 1]);
      BeamKinematics kin;
      beam_kinematics(el[k], a.r, a.R, b.r, b.R, kin);
      Vec7 s;
      const Vec12 f = beam_force(el[k], kin, velocities(a, b), s);
      loads.force_at(nodes[k], -f.segment<3>(0), a.r, a.r);
      loads.moment(nodes[k], -f.segment<3>(3));
      loads.force_at(nodes[k + 1], -f.segment<3>(6), b.r, b.r);
      loads.moment(nodes[k + 1], -f.segment<3>(9));
      // Section values at the element's two ends: the moment of the part
      // beyond on the part before (what the element puts on its first node,
      // minus what it puts on its last), the axial force, and the elastic
      // curvature M/EI of the Hermite element at its ends (from K d alone).
      const Vec7 se = el[k].K * kin.d;
      const LineSection& c = sec[k];
      const double ky[2] = {se[2] / c.EIy, se[5] / c.EIy}, kz[2] = {se[3] / c.EIz, se[6] / c.EIz};
      const Vec3 M1 = -f.segment<3>(3), M2 = f.segment<3>(9), t = kin.E.col(0);
      const double k1 = std::hypot(ky[0], kz[0]), k2 = std::hypot(ky[1], kz[1]);
      node_values(k, k == 0 ? 1 : 2, M1, t, s[0], k1, prev_M, prev_t, prev_N, prev_kappa, ctx, out);
      const double b1 = (M1 - M1.dot(t) * t).norm(), b2 = (M2 - M2.dot(t) * t).norm();
      const double to_stress = c.pipe ? c.outer_radius / c.second_moment : 0.0;  // elastic M r / I
      vm[k] = std::max(vm[k], pipe_von_mises(c, s[0], b1 * to_stress, M1.dot(t), a.r.z(), rho_g, water_level));
      vm[k + 1] = std::max(vm[k + 1], pipe_von_mises(c, s[0], b2 * to_stress, M2.dot(t), b.r.z(), rho_g, water_level));
      prev_M = M2, prev_t = t, prev_N = s[0], prev_kappa = k2;
    }
    node_values(N, 0, Vec3::Zero(), Vec3::Zero(), 0, 0, prev_M, prev_t, prev_N, prev_kappa, ctx, out);
    (void)tension, (void)bending, (void)curvature, (void)torque;
    // Touchdown: the node on the seabed nearest the last end.
    double* rest = out + 5 * P;
    rest[0] = -1;
    for (int q = 0; q < 3; ++q) rest[1 + q] = 0;
    if (seabed)
      for (int k = N; k >= 0; --k) {
        const Vec3& x = ctx.body(nodes[k]).r;
        if (x.z() <= z_bed) {
          rest[0] = k * l0;
          for (int q = 0; q < 3; ++q) rest[1 + q] = x[q];
          break;
        }
      }
  }

  // The values at node k: the average of the element ending there (prev_*,
  // if k > 0) and the one starting there (which: 1 only it, 2 both, 0 only
  // the previous one).
  void node_values(int k, int which, const Vec3& M, const Vec3& t, double N, double kappa, const Vec3& pM,
                   const Vec3& pt, double pN, double pkappa, const EvalContext& ctx, double* out) const {
    const int P = n() + 1;
    Vec3 Mm, tm;
    double Nm, km;
    if (which == 1) Mm = M, tm = t, Nm = N, km = kappa;
    else if (which == 0) Mm = pM, tm = pt, Nm = pN, km = pkappa;
    else Mm = 0.5 * (M + pM), tm = (t + pt).normalized(), Nm = 0.5 * (N + pN), km = 0.5 * (kappa + pkappa);
    const double Mt = Mm.dot(tm);
    out[k] = Nm;
    out[P + k] = (Mm - Mt * tm).norm();
    out[2 * P + k] = km;
    out[3 * P + k] = Mt;
    (void)ctx;
  }

  // Per element: the exact material and damping blocks and the geometric
  // part by central differences of B (beam_tangent); O(N) per Jacobian.
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    for (int k = 0; k < n(); ++k) {
      const BodyKin& a = ctx.body(nodes[k]);
      const BodyKin& b = ctx.body(nodes[k + 1]);
      Mat12 Kt, Ct;
      beam_tangent(el[k], a.r, a.R, b.r, b.R, velocities(a, b), Kt, Ct);
      const int body[2] = {nodes[k], nodes[k + 1]};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          sink.add(body[i], body[j], Kt.block<6, 6>(6 * i, 6 * j), Ct.block<6, 6>(6 * i, 6 * j));
    }
  }

  std::vector<ChannelSpec> channels() const override {
    const int P = n() + 1;
    return {{"tension", P, "N", "effective tension at each node (arc length k l0): the mean of the axial forces of the elements next to it", true},
            {"bending_moment", P, "N m", "bending moment magnitude at each node (mean of the elements' end moments)", true},
            {"curvature", P, "1/m", "curvature at each node from the unstressed shape: M/EI of the elements' ends, mean of the two", true},
            {"torque", P, "N m", "torsional moment at each node", true},
            {"von_mises", P, "Pa", "HMH stress at the outer fibre as line's, the larger of the two element ends at the node (pipe sections; else 0)", true},
            {"touchdown_arc_length", 1, "m", "arc length of the node on the seabed nearest the last end (-1: none)"},
            {"touchdown_position", 3, "m", "position of that node"}};
  }
  std::vector<int> bodies() const override { return nodes; }
  std::vector<std::vector<int>> coupled_bodies() const override {  // each element joins two neighbours
    std::vector<std::vector<int>> g;
    for (int k = 0; k < n(); ++k) g.push_back({nodes[k], nodes[k + 1]});
    return g;
  }
  std::vector<double> range_abscissa() const override {
    std::vector<double> s;
    for (int k = 0; k <= n(); ++k) s.push_back(k * l0);
    return s;
  }
  // Element k is the axis segment from node k to node k + 1.
  std::vector<AxisSegment> axis_segments() const override {
    std::vector<AxisSegment> s;
    for (int k = 0; k < n(); ++k) s.push_back({{nodes[k], Vec3::Zero()}, {nodes[k + 1], Vec3::Zero()}});
    return s;
  }
  double axis_radius() const override {  // the largest section's
    double r = 0;
    for (const LineSection& c : sec) r = std::max(r, 0.5 * c.diameter);
    return r;
  }
  bool draw(const EvalContext& ctx, const double* out, ElementDrawing& d) const override {
    d.group = "lines";
    d.covers_bodies = true;
    const int P = n() + 1;
    for (int k = 0; k < P; ++k) d.points.push_back(ctx.body(nodes[k]).r);
    const char* names[] = {"tension", "bending_moment", "curvature", "torque", "von_mises"};
    for (int q = 0; q < 5; ++q) d.point_values.push_back({names[q], std::vector<double>(out + q * P, out + (q + 1) * P)});
    std::vector<double> s = range_abscissa();
    d.point_values.push_back({"arc_length", std::move(s)});
    return true;
  }
  std::vector<StiffnessEstimate> stiffness() const override {
    std::vector<StiffnessEstimate> s;
    for (int k = 0; k < n(); ++k) {
      const LineSection& c = sec[k];
      const double EI = std::max(c.EIy, c.EIz), Ca = el[k].C(0, 0) / std::max(el[k].K(0, 0), 1e-300);
      s.push_back({c.EA / l0, Ca * c.EA / l0, nodes[k], nodes[k + 1], false});
      s.push_back({12 * EI / (l0 * l0 * l0), 0, nodes[k], nodes[k + 1], false});
      s.push_back({6 * EI / l0, 0, nodes[k], nodes[k + 1], true});
    }
    return s;
  }
};

// The section of each element: the `sections` entry covering its midpoint,
// else `section`. Reported: overlapping or empty ranges, uncovered elements.
bool element_sections(const ParamReader& r, int N, double L, std::vector<LineSection>& out) {
  bool ok = true;
  const bool has_default = r.has("section");
  const LineSection def = has_default ? read_section(r.sub("section")) : LineSection{};
  struct Range {
    double s0, s1;
    LineSection c;
  };
  std::vector<Range> ranges;
  const std::vector<ParamReader> items = r.has("sections") ? r.items("sections") : std::vector<ParamReader>{};
  for (const ParamReader& it : items) {
    const double s0 = it.number("from_arc"), s1 = it.number("to_arc");
    if (!(s1 > s0)) {
      it.error("to_arc", "a section range must end after it starts", std::to_string(s1), "> from_arc");
      ok = false;
      continue;
    }
    for (const Range& o : ranges)
      if (s0 < o.s1 && o.s0 < s1) {
        it.error("from_arc", "section ranges overlap", std::to_string(s0) + " .. " + std::to_string(s1),
                 "ranges that do not overlap");
        ok = false;
      }
    ranges.push_back({s0, s1, read_section(it.sub("section"))});
  }
  out.clear();
  for (int k = 0; k < N; ++k) {
    const double s = (k + 0.5) * L / N;
    const LineSection* c = has_default ? &def : nullptr;
    for (const Range& g : ranges)
      if (s >= g.s0 && s <= g.s1) c = &g.c;
    if (!c) {
      std::ostringstream m;
      m << "element " << k << " (midpoint at arc length " << s << " m) is in no 'sections' range and there is no 'section'";
      r.error("sections", m.str(), "", "ranges that cover 0 .. " + std::to_string(L) + ", or a 'section' for the rest");
      return false;
    }
    out.push_back(*c);
  }
  for (const LineSection& c : out)
    if (c.mass_per_length <= 0) return false;  // reported by read_section
  for (const LineSection& c : out)
    if (c.plastic) {
      r.error(has_default ? "section" : "sections", "a beam's elements are elastic: 'plasticity' is for a line's sections",
              "", "no 'plasticity' in a beam's section");
      return false;
    }
  for (const LineSection& c : out)
    if (!(c.EIy > 0 && c.EIz > 0 && c.GJ > 0)) {
      r.error(has_default ? "section" : "sections", "a beam needs bending and torsional stiffness (EI > 0, GJ > 0)",
              "", "EI > 0");
      return false;
    }
  return ok;
}

void build(const ParamReader& r, ModelBuilder& b) {
  const std::string name = r.str("name");
  const int N = r.integer("elements");
  if (!r.has("section") && !r.has("sections")) {
    r.error("section", "a beam needs a 'section' (or 'sections' covering its length)");
    return;
  }
  std::vector<Vec3> path;
  double geo = 0;
  if (N < 1 || !read_polyline(r, path, geo)) return;
  const double L = r.has("length") ? r.number("length") : geo;
  std::vector<LineSection> secs;
  if (!element_sections(r, N, L, secs)) return;
  const Environment& env = b.environment();
  const std::vector<Vec3> x = resample(path, N);
  const double l0 = L / N;
  // Element frames at the start (chord, z towards up) and node frames (x
  // along the mean of the chords next to the node).
  std::vector<Mat3> E0(N), R0(N + 1);
  for (int k = 0; k < N; ++k) E0[k] = frame_along(x[k + 1] - x[k]).toRotationMatrix();
  for (int k = 0; k <= N; ++k) {
    Vec3 t = k == 0 ? E0[0].col(0) : k == N ? E0[N - 1].col(0) : Vec3(E0[k - 1].col(0) + E0[k].col(0));
    if (t.norm() < 1e-9) t = E0[std::min(k, N - 1)].col(0);  // a path that turns back on itself
    R0[k] = frame_along(t).toRotationMatrix();
  }
  auto beam = std::make_unique<Beam>();
  beam->name = name;
  beam->type = "beam";
  beam->pointer = r.pointer();
  beam->l0 = l0;
  beam->sec = secs;
  beam->rho_g = env.water_density * b.model().gravity.norm();
  beam->water_level = env.water_level;
  const ParamReader damp = r.sub("damping");
  if (damp.has("ratio") && damp.has("time_constant")) damp.error("", "give ratio or time_constant, not both");
  // Lumped masses and rotary inertias (see the top of the file).
  std::vector<double> mass(N + 1, 0.0), Ix(N + 1, 0.0), It(N + 1, 0.0);
  for (int k = 0; k < N; ++k) {
    const LineSection& c = secs[k];
    const double mh = 0.5 * c.mass_per_length * l0;
    for (int j : {k, k + 1}) {
      mass[j] += mh;
      Ix[j] += mh * c.polar_radius2;
      It[j] += mh * (l0 * l0 / 12 + 0.5 * c.polar_radius2);
    }
  }
  for (int k = 0; k < N; ++k) {
    const LineSection& c = secs[k];
    BeamElementData e;
    e.l0 = l0;
    e.Q1 = R0[k].transpose() * E0[k];
    e.Q2 = R0[k + 1].transpose() * E0[k];
    e.K = beam_local_matrix(l0, c.EA, c.GJ, c.EIy, c.EIz);
    // Damping: stiffness-proportional per mode. time_constant: c = tau k for
    // all; ratio zeta: tau = 2 zeta / omega with omega the element's own
    // highest frequency of that mode on its share of the node masses (as
    // line's ratio is per SDE on its element mass): axial 2 EA/l0 / m_e,
    // torsion 2 GJ/l0 / I_x,e, bending 12 EI/l0 / I_t,e.
    double tau[4] = {0, 0, 0, 0};
    if (damp.has("time_constant")) {
      for (double& t : tau) t = damp.number("time_constant");
    } else if (damp.has("ratio")) {
      const double z = damp.number("ratio"), me = c.mass_per_length * l0;
      const double ix = me * c.polar_radius2, it = me * (l0 * l0 / 12 + 0.5 * c.polar_radius2);
      const double w[4] = {std::sqrt(2 * c.EA / l0 / me), std::sqrt(2 * c.GJ / l0 / ix), std::sqrt(12 * c.EIy / l0 / it),
                           std::sqrt(12 * c.EIz / l0 / it)};
      for (int q = 0; q < 4; ++q) tau[q] = 2 * z / w[q];
    }
    e.C = beam_local_matrix(l0, c.EA, c.GJ, c.EIy, c.EIz, tau);
    beam->el.push_back(e);
  }
  for (int k = 0; k <= N; ++k) {
    BodyDef body;
    body.name = name + "." + std::to_string(k);
    body.type = "rigid";
    body.pointer = r.pointer();
    body.kind = BodyKind::Rigid;
    body.mass = mass[k];
    body.inertia = Vec3(Ix[k], It[k], It[k]).asDiagonal();
    body.inertia_inv = body.inertia.inverse();
    body.position = x[k];
    body.orientation = Quat(R0[k]);
    beam->nodes.push_back(int(b.model().bodies.size()));
    b.add_body(std::move(body));
  }
  auto& index = b.model().body_index;
  index[name + ".first"] = beam->nodes.front();
  index[name + ".last"] = beam->nodes.back();
  // Fluid loads: each element's halves as Morison cylinders on its two
  // nodes, of length l0/2 along the element and centred on the node, fixed
  // in the node's frame (which turns with the beam's tangent there, within
  // the element's local rotations): the tributary lumping of the mass,
  // applied to the loads, so that buoyancy and drag act at the node as the
  // weight does (a half element's buoyancy at its own centroid would bend
  // the end elements by rho g A l^2/8 against their weight at the node).
  // Seabed contact at each node for its tributary length.
  const bool seabed = read_seabed_contact(r, env, beam->z_bed);
  beam->seabed = seabed;
  for (int k = 0; k < N; ++k) {
    const Vec3 along = (x[k + 1] - x[k]).normalized();
    for (int h = 0; h < 2; ++h) {
      const int j = k + h;
      const Vec3 half = R0[j].transpose() * (0.25 * l0 * along);  // node frame
      b.add_force(make_morison(piece_morison(r, b.model().gravity, env, secs[k], beam->nodes[j], -half, half),
                               name + ".hydro." + std::to_string(k) + "." + std::to_string(h)));
    }
  }
  if (seabed && std::isfinite(env.water_depth) && env.seabed.stiffness > 0)
    for (int k = 0; k <= N; ++k) {
      SeabedSpec ss = piece_seabed(r, env, beam->nodes[k], {Vec3::Zero()}, (k == 0 || k == N) ? 0.5 * l0 : l0);
      ss.axis = Vec3::UnitX();
      b.add_force(make_seabed(ss, name + ".seabed." + std::to_string(k)));
    }
  const int first = beam->nodes.front(), last = beam->nodes.back();
  b.add_force(std::move(beam));
  const ParamReader ends = r.sub("ends");
  add_end(ends.sub("first"), b, name + ".end_first", first, Vec3::Zero(), x.front());
  add_end(ends.sub("last"), b, name + ".end_last", last, Vec3::Zero(), x.back());
}

}  // namespace

void register_beam(Registry& reg) {
  TypeInfo t;
  t.name = "beam";
  t.category = Category::Assembly;
  t.summary = "a slender structure (a stinger, a boom) of N corotational 3-D Euler-Bernoulli beam finite elements "
              "between N + 1 six-DOF node bodies NAME.0 ... NAME.N (lumped mass), stress-free in its initial geometry, "
              "with a section per arc-length range, Morison loads, buoyancy and seabed contact at the nodes";
  t.params = {
      param("elements", PType::Integer, "number of beam elements N (node bodies NAME.0 ... NAME.N)").ge(1).le(100000).req(),
      param("from", PType::Vec3, "initial position of the first end").u("m"),
      param("to", PType::Vec3, "initial position of the last end").u("m"),
      param("path", PType::Vec3List, "initial (stress-free) geometry as a polyline, instead of from/to; the nodes "
            "are at equal arc length along it").u("m"),
      param("length", PType::Number, "unstressed length (elements length/N); default the initial geometry's").u("m").gt(0),
      param("section", PType::Object, "pipe geometry and material, or direct properties (EI > 0); the section "
            "where no 'sections' range covers an element").with(section_params()),
      param("sections", PType::ObjectList, "variable section: each element takes the range that covers its midpoint "
            "(arc length from the first end), else 'section'").with({
          param("from_arc", PType::Number, "start of the range").u("m").ge(0).req(),
          param("to_arc", PType::Number, "end of the range").u("m").ge(0).req(),
          param("section", PType::Object, "the section in the range").with(section_params()).req()}),
      param("hydro", PType::Object, "Morison coefficients, on each node for its half elements").with(hydro_fields()),
      param("buoyancy", PType::Bool, "buoyancy of the wet part of every half element").def(true),
      param("seabed_contact", PType::Bool, "contact of the nodes with the environment's seabed").def(false),
      param("seabed_offset", PType::Number, "the axis touches when this close above the seabed (0: the axis rests on it)").u("m").ge(0).def(0.0),
      param("damping", PType::Object, "structural damping, stiffness-proportional per mode (axial, torsion, bending)").with({
          param("ratio", PType::Number, "fraction of critical at each element's own highest frequency of each mode").ge(0),
          param("time_constant", PType::Number, "c = time_constant * k for every mode").u("s").ge(0)}),
      param("ends", PType::Object, "end conditions").with({
          param("first", PType::Object, "the first end (node NAME.0)").with(end_fields()),
          param("last", PType::Object, "the last end (node NAME.N)").with(end_fields())})};
  t.outputs = Beam().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
