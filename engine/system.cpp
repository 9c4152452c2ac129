#include "engine/system.hpp"

#include <cmath>

namespace offdyn {

namespace rl = rigid_layout;
namespace pl = point_layout;

System::System(const Model& model) : model_(model) {
  ws_.kin.resize(model.bodies.size());
  ws_.loads.resize(model.bodies.size());
  ws_.outputs.assign(model.output_size, 0.0);
  ydot_scratch_.assign(model.state_size, 0.0);
}

std::vector<double> System::initial_state() const {
  std::vector<double> y(model_.state_size, 0.0);
  for (const auto& b : model_.bodies) {
    if (!b.dynamic()) continue;
    double* s = y.data() + b.state_offset;
    if (b.kind == BodyKind::Rigid) {
      for (int i = 0; i < 3; ++i) s[rl::r + i] = b.position[i];
      s[rl::p] = b.orientation.w();
      s[rl::p + 1] = b.orientation.x();
      s[rl::p + 2] = b.orientation.y();
      s[rl::p + 3] = b.orientation.z();
      for (int i = 0; i < 3; ++i) s[rl::v + i] = b.velocity[i];
      for (int i = 0; i < 3; ++i) s[rl::w + i] = b.angular_velocity[i];
    } else {
      for (int i = 0; i < 3; ++i) s[pl::r + i] = b.position[i];
      for (int i = 0; i < 3; ++i) s[pl::v + i] = b.velocity[i];
    }
  }
  return y;
}

void System::kinematics(double t, const double* y) {
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    BodyKin& k = ws_.kin[i];
    switch (b.kind) {
      case BodyKind::Ground:
        k = BodyKin{};
        k.r = b.position;
        k.R = b.orientation.toRotationMatrix();
        break;
      case BodyKind::Kinematic: {
        const Mat3 R0 = b.orientation.toRotationMatrix();
        if (!b.motion) {
          k = BodyKin{};
          k.r = b.position;
          k.R = R0;
          break;
        }
        const PoseSample p = b.motion->pose(t);
        k.r = b.position + p.offset;
        k.R = p.rotation * R0;
        k.v = p.velocity;
        k.w = p.omega;
        k.a = p.acceleration;
        k.alpha = p.alpha;
        break;
      }
      case BodyKind::PointMass: {
        const double* s = y + b.state_offset;
        k.r = Vec3(s[pl::r], s[pl::r + 1], s[pl::r + 2]);
        k.R.setIdentity();
        k.v = Vec3(s[pl::v], s[pl::v + 1], s[pl::v + 2]);
        k.w.setZero();
        break;
      }
      case BodyKind::Rigid: {
        const double* s = y + b.state_offset;
        // Normalise at evaluation: the integrated quaternion drifts off the unit sphere.
        Quat q(s[rl::p], s[rl::p + 1], s[rl::p + 2], s[rl::p + 3]);
        q.normalize();
        k.r = Vec3(s[rl::r], s[rl::r + 1], s[rl::r + 2]);
        k.R = q.toRotationMatrix();
        k.v = Vec3(s[rl::v], s[rl::v + 1], s[rl::v + 2]);
        k.w = k.R * Vec3(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
        break;
      }
    }
  }
}

void System::rhs(double t, const double* y, double* ydot) {
  ++rhs_count_;
  kinematics(t, y);
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    ws_.loads[i].force = b.dynamic() ? Vec3(b.mass * model_.gravity) : Vec3::Zero();
    ws_.loads[i].moment.setZero();
  }
  const EvalContext ctx(t, ws_.kin.data());
  Loads loads(ws_.loads.data());
  for (std::size_t e = 0; e < model_.forces.size(); ++e)
    model_.forces[e]->apply(ctx, loads, ws_.outputs.data() + model_.force_output_offset[e]);

  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    BodyKin& k = ws_.kin[i];
    const BodyLoad& L = ws_.loads[i];
    const double* s = y + b.state_offset;
    double* d = ydot + b.state_offset;
    k.a = L.force / b.mass;
    if (b.kind == BodyKind::PointMass) {
      for (int j = 0; j < 3; ++j) d[pl::r + j] = k.v[j], d[pl::v + j] = k.a[j];
      continue;
    }
    // Euler's equations in body axes: I w' = tau - w x I w.
    const Vec3 wb(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
    const Vec3 tau = k.R.transpose() * L.moment;
    const Vec3 wdot = b.inertia_inv * (tau - wb.cross(b.inertia * wb));
    k.alpha = k.R * wdot;
    Quat q(s[rl::p], s[rl::p + 1], s[rl::p + 2], s[rl::p + 3]);
    q.normalize();
    // p' = 1/2 p (x) (0, w_body)
    const Quat pd = q * Quat(0, wb.x(), wb.y(), wb.z());
    for (int j = 0; j < 3; ++j) d[rl::r + j] = k.v[j], d[rl::v + j] = k.a[j], d[rl::w + j] = wdot[j];
    d[rl::p] = 0.5 * pd.w();
    d[rl::p + 1] = 0.5 * pd.x();
    d[rl::p + 2] = 0.5 * pd.y();
    d[rl::p + 3] = 0.5 * pd.z();
  }
}

void System::project(double* y) const {
  for (const auto& b : model_.bodies) {
    if (b.kind != BodyKind::Rigid) continue;
    double* p = y + b.state_offset + rl::p;
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (n > 0 && std::isfinite(n))
      for (int j = 0; j < 4; ++j) p[j] /= n;
  }
}

std::string System::check(const double* y) const {
  const double lim = model_.divergence_limit;
  for (const auto& b : model_.bodies) {
    if (!b.dynamic()) continue;
    const double* s = y + b.state_offset;
    const int n = b.state_size();
    for (int j = 0; j < n; ++j) {
      if (std::isfinite(s[j]) && std::abs(s[j]) <= lim) continue;
      const int pos = b.kind == BodyKind::Rigid ? (j < 3 ? 0 : j < 7 ? 1 : j < 10 ? 2 : 3)
                                                : (j < 3 ? 0 : 2);
      static const char* what[] = {"position", "orientation", "velocity", "angular velocity"};
      return "body '" + b.name + "' " + what[pos] +
             (std::isfinite(s[j]) ? " ran away (|value| " + std::to_string(std::abs(s[j])) +
                                        " beyond the divergence limit)"
                                  : " is not finite (NaN or Inf)");
    }
  }
  for (std::size_t e = 0; e < model_.forces.size(); ++e) {
    const int off = model_.force_output_offset[e];
    const int end = e + 1 < model_.forces.size() ? model_.force_output_offset[e + 1]
                                                 : model_.output_size;
    for (int j = off; j < end; ++j)
      if (!std::isfinite(ws_.outputs[j]))
        return "element '" + model_.forces[e]->name + "' produced a non-finite output";
  }
  return {};
}

void System::sample(double t, const double* y, const std::vector<const Channel*>& channels,
                    double* row) {
  rhs(t, y, ydot_scratch_.data());
  --rhs_count_;  // sampling is not counted as solver work
  int col = 0;
  for (const Channel* c : channels) {
    const BodyKin* k = c->source == Channel::Source::Element ? nullptr : &ws_.kin[c->index];
    Vec3 v = Vec3::Zero();
    switch (c->source) {
      case Channel::Source::BodyPosition: v = k->r; break;
      case Channel::Source::BodyVelocity: v = k->v; break;
      case Channel::Source::BodyAcceleration: v = k->a; break;
      case Channel::Source::BodyAngularVelocity: v = k->R.transpose() * k->w; break;
      case Channel::Source::BodyEuler: {
        // Columns x|y|z hold the rotation about that axis: roll, pitch, yaw.
        const Vec3 e = matrix_to_euler_zyx(k->R);
        v = Vec3(e[2], e[1], e[0]);
        break;
      }
      case Channel::Source::Element:
        for (int j = 0; j < c->size; ++j) row[col++] = ws_.outputs[c->index + j];
        continue;
    }
    for (int j = 0; j < 3; ++j) row[col++] = v[j];
  }
}

}  // namespace offdyn
