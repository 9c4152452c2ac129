// `rao`: a vessel's 6-DOF motion from displacement RAOs driven by the scene's
// waves (regular or irregular). Per wave component i and DOF j, in vessel
// axes: x_j = r(t) sum_i a_i |R_j(omega_i, beta_i)| cos(theta_i + eps_ij),
// theta_i the wave phase at the RAO reference point, beta_i the relative
// heading, r(t) the waves' fade-in. Translations of the reference point and
// rotations about it (ZYX) are turned into the pose of the body's origin.
#include <cmath>

#include "engine/model_builder.hpp"
#include "modules/modules.hpp"
#include "modules/rao_table.hpp"

namespace offdyn {
namespace {

class RaoMotion : public Motion {
 public:
  struct Term {
    double amplitude, omega, phase;  // a |R|, omega, phase of cos() at t = 0
  };
  std::vector<Term> dof[6];  // vessel axes
  Mat3 Rh = Mat3::Identity();  // vessel heading
  Vec3 ref = Vec3::Zero();     // reference point from the body's origin, world (heading) axes
  const Environment* env = nullptr;

  bool is_pose() const override { return true; }

  ScalarSample series(int j, double t) const {
    ScalarSample g;
    for (const Term& k : dof[j]) {
      const double c = std::cos(k.omega * t + k.phase), s = std::sin(k.omega * t + k.phase);
      g.value += k.amplitude * c;
      g.rate -= k.amplitude * k.omega * s;
      g.accel -= k.amplitude * k.omega * k.omega * c;
    }
    double r[3];
    env->wave_ramp(t, r);
    return {r[0] * g.value, r[1] * g.value + r[0] * g.rate, r[2] * g.value + 2 * r[1] * g.rate + r[0] * g.accel};
  }

  PoseSample pose(double t) const override {
    ScalarSample q[6];
    for (int j = 0; j < 6; ++j) q[j] = series(j, t);
    const PoseSample v = pose_from_dofs(q);  // of the reference point, vessel axes
    PoseSample p;
    p.rotation = Rh * v.rotation * Rh.transpose();
    p.omega = Rh * v.omega;
    p.alpha = Rh * v.alpha;
    // The origin turns about the reference point: x_o = x_ref + R (x_o0 - x_ref0).
    const Vec3 c = p.rotation * ref;  // from the origin to the reference point, now
    p.offset = Rh * v.offset - (c - ref);
    p.velocity = Rh * v.velocity - p.omega.cross(c);
    p.acceleration = Rh * v.acceleration - p.alpha.cross(c) - p.omega.cross(p.omega.cross(c));
    return p;
  }
};

const std::vector<ParamSpec>& conventions_fields() {
  static const std::vector<ParamSpec> f = {
      param("phase", PType::Choice, "response leads or lags the wave crest at the reference point").one_of({"lead", "lag"}),
      param("phase_units", PType::Choice, "units of the phases").one_of({"deg", "rad"}),
      param("rotation_units", PType::Choice, "rotational RAOs per metre of wave amplitude").one_of({"deg", "rad"}),
      param("frequency", PType::Choice, "what the table's frequencies are").one_of({"rad/s", "hz", "period"}),
      param("heading", PType::Choice, "relative heading (from the bow towards port): where the waves go to or come from").one_of({"going_to", "coming_from"}),
      param("symmetry", PType::Choice, "xz: port-starboard symmetric table with headings 0..180 deg").one_of({"none", "xz"}),
      param("reference_point", PType::Vec3, "where the RAOs are given: vessel axes, from the body's position").u("m")};
  return f;
}

void build(const ParamReader& r, ModelBuilder& b) {
  auto m = std::make_unique<RaoMotion>();
  const Environment& env = b.environment();
  m->env = &env;
  const auto table = RaoTable::read(b.resolve_file(r.str("rao")), r.raw("conventions"), r.ptr("rao"), b.diag());
  if (!table) return;
  const double heading = r.number("heading_deg") * M_PI / 180;
  m->Rh = euler_zyx_to_matrix(heading, 0, 0);
  const auto& rp = table->conventions().reference_point;
  m->ref = m->Rh * Vec3(rp[0], rp[1], rp[2]);
  const Vec3 at = r.vec3("position") + m->ref;  // reference point in the wave field
  for (const WaveComponent& w : env.wave_components()) {
    double beta = w.direction - heading;  // where the waves go to, relative to the bow
    if (table->conventions().heading_coming_from) beta += M_PI;
    const double theta0 = w.phase - w.wavenumber * (std::cos(w.direction) * at.x() + std::sin(w.direction) * at.y());
    for (int j = 0; j < 6; ++j) {
      if (!table->has(j)) continue;
      const RaoSample s = table->sample(j, w.omega, beta);
      m->dof[j].push_back({w.amplitude * s.amplitude, w.omega, theta0 + s.phase});
    }
  }
  b.add_motion(r, std::move(m));
}

}  // namespace

void register_rao_motion(Registry& reg) {
  TypeInfo t;
  t.name = "rao";
  t.category = Category::Motion;
  t.summary = "6-DOF vessel motion from displacement RAOs (JSON or CSV table) driven by the environment's waves";
  t.params = {param("rao", PType::String, "RAO table file (.json or .csv), relative to the scene").req(),
              param("heading_deg", PType::Number, "vessel heading: its x axis (bow) from world +x towards +y").u("deg").def(0.0),
              param("position", PType::Vec3, "world position of the vessel (the body's position) in the wave field").u("m").def({0, 0, 0}),
              param("conventions", PType::Object, "conventions of the table (override the table's own)").with(conventions_fields())};
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
