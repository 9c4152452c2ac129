#include "modules/line/reel_winding.hpp"

#include <sstream>

namespace offdyn {

// A turn of more than this within one step cannot be told from a turn the
// other way (the angle is counted from the raw one in (-pi, pi]).
constexpr double kMaxReelTurnPerStep = 0.75 * M_PI;

std::string ReelWinding::fault(const EvalContext& ctx, const std::string& line) const {
  if (!ctx.history) return {};
  const double* h = ctx.history + link.owner->history_offset + history_index;
  const double step_turn = DrumLink::wrap(link.raw_angle(ctx) - h[1]);
  std::ostringstream m;
  if (std::abs(step_turn) > kMaxReelTurnPerStep) {
    m << "line '" << line << "': its reel turned " << std::abs(step_turn) << " rad within one step at t = " << ctx.t
      << " s (more than " << kMaxReelTurnPerStep << " rad per step cannot be counted in turns); take smaller steps";
    return m.str();
  }
  const double a = turn(ctx);
  if (!(a > capacity() * (1 + 1e-12))) return {};
  m << "line '" << line << "' unwound its reel past the stored pipe at t = " << ctx.t << " s: the reel turned "
    << a << " rad, the " << stored << " stored elements last to " << capacity() << " rad ("
    << capacity() * link.radius << " m at the winding radius); store more elements (reel.stored)";
  return m.str();
}

std::vector<ParamSpec> reel_fields() {
  return {param("body", PType::BodyName, "the reel: a rigid body turning about `axis` through its origin (give it "
                "its revolute joint to the vessel among the joints)").req(),
          param("frame", PType::BodyName, "the body the reel turns in (the vessel); its turn is counted relative "
                "to this body").def("ground"),
          param("axis", PType::Vec3, "the reel's axis, reel body frame").def(Vec3(0, 1, 0)),
          param("radius", PType::Number, "winding radius: the pipe axis on the reel (the present layer)").u("m").gt(0).req(),
          param("stored", PType::Integer, "elements wound on the reel behind the take-off point at the start "
                "(bodies NAME.N ...)").ge(1).le(100000).req()};
}

namespace {
Mat3 rotation_about(const Vec3& a, double angle) { return Eigen::AngleAxisd(angle, a).toRotationMatrix(); }
}  // namespace

ReelSetup setup_reel(const ParamReader& r, const ParamReader& ends, ModelBuilder& b, const std::vector<Vec3>& nodes,
                     const Quat& last_frame, double l) {
  const ParamReader p = r.sub("reel");
  ReelSetup s;
  s.pointer = p.pointer();
  if (r.has("payout")) {
    r.error("payout", "a line's last end is paid out through a guide or wound on a reel, not both", "",
            "either 'payout' or 'reel'");
    return s;
  }
  if (ends.sub("last").str("joint") != "free")
    ends.sub("last").error("joint", "the last end of a line wound on a reel is held by the reel",
                           "\"" + ends.sub("last").str("joint") + "\"", "no joint at the last end (\"free\")");
  s.reel_body = b.body(p.str("body"), p.ptr("body"));
  const int frame = b.body(p.str("frame"), p.ptr("frame"));
  if (!p.valid() || !r.valid()) return s;
  const BodyDef& reel = b.model().bodies[s.reel_body];
  if (reel.kind != BodyKind::Rigid) {
    p.error("body", "the reel must be a rigid body with its inertia", "body '" + reel.name + "'", "a rigid body");
    return s;
  }
  if (frame == s.reel_body) {
    p.error("frame", "the reel turns relative to another body", "\"" + p.str("frame") + "\"", "the vessel (or ground)");
    return s;
  }
  const Mat3 Rr = b.initial_rotation(s.reel_body), Rf = b.initial_rotation(frame);
  const Vec3 a_local = p.vec3("axis");
  if (a_local.norm() < 1e-12) {
    p.error("axis", "the reel's axis has zero length", "[0, 0, 0]", "a direction in the reel body's frame");
    return s;
  }
  s.axis = (Rr * a_local).normalized();
  s.centre = b.initial_position({s.reel_body, Vec3::Zero()});
  s.radius = p.number("radius");
  // The take-off point: the line's last end, on the winding circle, leaving along its tangent.
  const Vec3 T = nodes.back(), d = (nodes.back() - nodes[nodes.size() - 2]).normalized();
  Vec3 rp = T - s.centre;
  rp -= rp.dot(s.axis) * s.axis;
  const double tol = 1e-3 * s.radius;
  if (std::abs(rp.norm() - s.radius) > tol || std::abs(d.dot(s.axis)) > 1e-3 || std::abs(d.dot(rp.normalized())) > 1e-3) {
    std::ostringstream found;
    found << "the last end " << rp.norm() << " m from the axis, leaving at " << std::asin(std::min(1.0, std::abs(d.dot(rp.normalized())))) * 180 / M_PI
          << " deg off the tangent";
    p.error("radius", "the line's last end must start at a take-off point of the reel: on the winding circle "
            "(radius from the axis through the reel body's origin), the line arriving along its tangent",
            found.str(), "the path's end " + std::to_string(s.radius) + " m from the axis, tangent to the circle");
    return s;
  }
  s.winding.stored = p.integer("stored");
  if (!(l < 2 * s.radius)) {
    p.error("radius", "an element must be shorter than the reel's diameter", std::to_string(s.radius) + " m",
            "> " + std::to_string(0.5 * l) + " m (or more elements)");
    return s;
  }
  // The stored pipe goes on round the circle the way the line arrives:
  // sign +1 when it turns positively about the axis. Unwinding turns the
  // reel the other way.
  const int wrap_sign = s.axis.dot(rp.cross(d)) > 0 ? 1 : -1;
  s.winding.sense = -wrap_sign;
  s.winding.delta = 2 * std::asin(0.5 * l / s.radius);
  Vec3 x = T;
  for (int j = 0; j < s.winding.stored; ++j) {
    const Mat3 Q = rotation_about(s.axis, wrap_sign * (j + 0.5) * s.winding.delta);
    const Mat3 Qn = rotation_about(s.axis, wrap_sign * (j + 1) * s.winding.delta);
    x = s.centre + (T - s.centre - rp) + Qn * rp;  // the chord's far node on the circle
    s.nodes.push_back(x);
    s.frames.push_back(Quat(Q * last_frame.toRotationMatrix()));
  }
  // The turn counted about the axis: joint-like frames with z along it, equal in the world at the start.
  Mat3 W;
  const Vec3 ref = std::abs(s.axis.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  W.col(2) = s.axis;
  W.col(0) = (ref - ref.dot(s.axis) * s.axis).normalized();
  W.col(1) = W.col(2).cross(W.col(0));
  s.winding.link.frame = frame, s.winding.link.drum = s.reel_body;
  s.winding.link.F1 = Rf.transpose() * W;
  s.winding.link.F2 = Rr.transpose() * W;
  s.winding.link.radius = s.radius;
  s.ok = true;
  return s;
}

void add_reel_holds(ModelBuilder& b, const ReelSetup& s, const ReelWinding* winding, const std::string& name,
                    const std::vector<int>& stored_elems) {
  const Mat3 R1 = b.initial_rotation(s.reel_body);
  const Vec3 r1 = b.initial_position({s.reel_body, Vec3::Zero()});
  for (std::size_t j = 0; j < stored_elems.size(); ++j) {
    auto h = std::make_unique<ReelHold>();
    h->name = name + ".reel." + std::to_string(j);
    h->type = "reel";
    h->pointer = s.pointer;
    h->kind = RigidJoint::Kind::Fixed;
    h->body1 = s.reel_body, h->body2 = stored_elems[j];
    // Held at the element's centre, in the frames it starts in: a fixed joint closed where built.
    const Vec3 c = b.initial_position({stored_elems[j], Vec3::Zero()});
    h->s1 = R1.transpose() * (c - r1);
    h->s2 = Vec3::Zero();
    h->F1 = R1.transpose();
    h->F2 = b.initial_rotation(stored_elems[j]).transpose();
    h->reel = winding;
    h->j = int(j);
    h->last = j + 1 == stored_elems.size();
    b.add_constraint(std::move(h));
  }
}

}  // namespace offdyn
