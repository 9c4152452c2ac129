// The System's services around the integration proper: switch functions,
// constraint residuals, faults and state checks, output sampling, and what
// happens when a stage begins (switching joints, holding locks, the
// supports' start poses) or a static stage ends (the elements' notes).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/system.hpp"

namespace offdyn {

int System::force_switch_count() const {
  int n = 0;
  for (const auto& f : model_.forces) n += f->switch_count();
  return n;
}

int System::switch_count() const {
  int n = force_switch_count();
  for (const auto& c : model_.constraints) n += c->switch_count();
  return n;
}

void System::switches(double t, const double* y, double* g) {
  kinematics(t, y);
  const EvalContext ctx = context(t);
  for (const auto& f : model_.forces) {
    f->switches(ctx, g);
    g += f->switch_count();
  }
  for (const auto& c : model_.constraints) {
    c->switches(ctx, g);
    g += c->switch_count();
  }
}

std::pair<double, double> System::constraint_residual(double t, const double* y) {
  if (!has_constraints()) return {0, 0};
  kinematics(t, y);
  constraints_->evaluate(context(t));  // with the history: a constraint may switch on it (a reel's holds)
  gather_velocities(y);
  constraints_->velocity_residual(u_.data(), res_.data());
  double v = 0;
  for (double r : res_) v = std::max(v, std::abs(r));
  return {constraints_->max_abs_phi(), v};
}

std::string System::fault() const {
  const EvalContext ctx = context(kin_t_);
  for (const auto& f : model_.forces) {
    std::string m = f->fault(ctx);
    if (!m.empty()) return m;
  }
  return {};
}

std::string System::check(const double* y) const {
  if (!constraint_failure_.empty()) return constraint_failure_;
  if (std::string m = fault(); !m.empty()) return m;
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
                    : model_.constraints.empty() ? model_.output_size
                                                 : model_.constraint_output_offset[0];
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
    const bool element = c->source == Channel::Source::Element || c->source == Channel::Source::Sum;
    const BodyKin* k = element ? nullptr : &ws_.kin[c->index];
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
      case Channel::Source::Sum:  // output.sums: element channels added component by component
        for (int j = 0; j < c->size; ++j) {
          double s = 0;
          for (int off : model_.sum_terms[c->index]) s += ws_.outputs[off + j];
          row[col++] = s;
        }
        continue;
    }
    for (int j = 0; j < 3; ++j) row[col++] = v[j];
  }
}

double System::position_scale(const double* y) const {
  double s = 0;
  for (const auto& b : model_.bodies)
    if (b.dynamic()) s = std::max(s, Vec3(y[b.state_offset], y[b.state_offset + 1], y[b.state_offset + 2]).norm());
  return s;
}

std::string System::begin_stage(const Stage& stage, double t, const double* y) {
  in_static_stage_ = stage.kind == Stage::Kind::Static;
  if (in_static_stage_) kinematics(t, y), stage_start_kin_ = ws_.kin;
  if (stage.release.empty() && stage.engage.empty()) return {};
  ConstraintSolver& cs = *constraints_;  // the scene only names existing constraints
  std::vector<char> before;
  for (int c : stage.engage) before.push_back(cs.enabled(c));
  for (int c : stage.release) cs.set_enabled(c, false);
  for (int c : stage.engage) cs.set_enabled(c, true);
  if (stage.engage.empty()) return {};
  kinematics(t, y);
  cs.evaluate(context(t));
  cs.hold(stage.engage);  // locks hold where they are now
  if (stage.kind == Stage::Kind::Static) {
    cs.capture_offsets(stage.engage);
    return {};
  }
  const double size = std::max(1.0, position_scale(y));  // joints count as closed within 1e-8 of it
  std::vector<double> u(nu_), rate(cs.rows());
  get_velocities(y, u.data());
  cs.velocity_residual(u.data(), rate.data());
  for (int c : stage.engage) {
    const bool lock = model_.constraints[c]->holds_where_engaged();
    double gap = 0;  // a lock: how fast its coordinates move, per second
    for (int r = 0; r < model_.constraints[c]->rows(); ++r)
      gap = std::max(gap, std::abs(lock ? rate[cs.row_offset(c) + r] : cs.row_data()[cs.row_offset(c) + r].phi));
    if (gap > 1e-8 * size) {
      for (std::size_t i = 0; i < stage.engage.size(); ++i) cs.set_enabled(stage.engage[i], before[i]);  // as it was
      std::ostringstream msg;
      msg << "stage " << stage.pointer << " engages '" << model_.constraints[c]->name << "', which is "
          << (lock ? "moving at " : "open by ") << gap << (lock ? " (m/s or rad/s)" : " (m or rad)") << " at t = " << t
          << " s; engage it in a static stage, which "
          << (lock ? "holds it where it is at the stage's start" : "closes it over its load steps");
      return msg.str();
    }
  }
  return {};
}

std::vector<std::string> System::static_notes(double t, const double* y) {
  std::vector<std::string> out;
  if (!in_static_stage_) return out;
  kinematics(t, y);
  const EvalContext ctx = context(t);
  for (const auto& f : model_.forces)
    if (std::string n = f->static_note(ctx); !n.empty()) out.push_back(std::move(n));
  return out;
}

std::vector<std::string> System::new_warnings(double t, const double* y) {
  std::vector<std::string> out;
  kinematics(t, y);
  const EvalContext ctx = context(t);
  for (std::size_t e = 0; e < model_.forces.size(); ++e)
    for (auto& [topic, message] : model_.forces[e]->warnings(ctx)) {
      const std::pair<int, int> key(int(e), topic);
      if (std::find(warned_.begin(), warned_.end(), key) != warned_.end()) continue;
      warned_.push_back(key);
      out.push_back(std::move(message));
    }
  return out;
}

}  // namespace offdyn
