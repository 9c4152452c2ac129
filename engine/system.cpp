#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace offdyn {

namespace rl = rigid_layout;
namespace pl = point_layout;

System::System(const Model& model) : model_(model) {
  ws_.kin.resize(model.bodies.size());
  ws_.loads.resize(model.bodies.size());
  ws_.outputs.assign(model.output_size, 0.0);
  ws_.history.assign(model.history_size, 0.0);
  ydot_scratch_.assign(model.state_size, 0.0);
  uoff_.assign(model.bodies.size(), -1);
  for (std::size_t b = 0; b < model.bodies.size(); ++b)
    if (model.bodies[b].dynamic()) uoff_[b] = nu_, nu_ += model.bodies[b].kind == BodyKind::Rigid ? 6 : 3;
  for (const auto& f : model.forces)
    if (f->has_added_mass()) added_elements_.push_back(f.get());
  for (std::size_t e = 0; e < model.forces.size(); ++e)
    (model.forces[e]->has_jacobian() ? analytic_elements_ : local_elements_).push_back(int(e));
  jac_loads_.resize(model.bodies.size());
  local_ = std::make_unique<LocalDifferences>(model);
  block_sum_ = std::make_unique<BlockSum>(model);
  if (!added_elements_.empty()) {
    added_world_.assign(model.bodies.size(), Mat6::Zero());
    added_u_ = minv_ = added_body_ = added_world_;
    added_used_.assign(model.bodies.size(), 0);
    minv_used_ = unformed_ = added_used_;
  }
  jointed_.assign(model.bodies.size(), 0);
  for (const auto& c : model.constraints) jointed_[c->body1] = jointed_[c->body2] = 1;
  if (!model.constraints.empty()) {
    constraints_ = std::make_unique<ConstraintSolver>(model);
    if (has_added_mass()) constraints_->set_mass_inverse(minv_.data(), minv_used_.data());
    const int nu = constraints_->velocity_size();
    u_.assign(nu, 0.0), acc_.assign(nu, 0.0), du_.assign(nu, 0.0), res_.assign(constraints_->rows(), 0.0);
  }
  if (has_history()) reset_history(0.0, initial_state().data());
}

void System::reset_history(double t, const double* y) {
  if (!has_history()) return;
  kinematics(t, y);
  const EvalContext ctx = context(t);
  for (const auto& f : model_.forces)
    if (f->history_size() > 0) f->init_history(ctx, ws_.history.data() + f->history_offset);
}

void System::commit(double t, const double* y) {
  if (!has_history()) return;
  kinematics(t, y);
  const EvalContext ctx = context(t);  // reads the history before any element's commit changes it
  for (const auto& f : model_.forces)
    if (f->history_size() > 0) f->commit(ctx, ws_.history.data() + f->history_offset);
}

void System::gather_velocities(const double* y) { get_velocities(y, u_.data()); }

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
  kin_t_ = t;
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

void System::static_forces(double t, const double* y, double* f, bool mass_inverse) {
  kinematics(t, y);
  apply_loads(t);
  if (has_added_mass()) compute_added_mass(t, mass_inverse);  // for implicit solvers' residuals
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    double* fi = f + velocity_offset(int(i));
    for (int j = 0; j < 3; ++j) fi[j] = ws_.loads[i].force[j];
    if (b.kind != BodyKind::Rigid) continue;
    const Vec3 tau = ws_.kin[i].R.transpose() * ws_.loads[i].moment;  // body axes, like omega
    for (int j = 0; j < 3; ++j) fi[3 + j] = tau[j];
  }
}

void System::apply_loads(double t) {
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    ws_.loads[i].force = b.dynamic() ? Vec3(gravity_scale_ * b.mass * model_.gravity) : Vec3::Zero();
    ws_.loads[i].moment.setZero();
  }
  const EvalContext ctx = context(t);
  Loads loads(ws_.loads.data());
  for (std::size_t e = 0; e < model_.forces.size(); ++e)
    if (!skip_analytic_ || !model_.forces[e]->has_jacobian())
      model_.forces[e]->apply(ctx, loads, ws_.outputs.data() + model_.force_output_offset[e]);
}

namespace {
// An element's world blocks (JacobianSink) in velocity coordinates: rows
// S_i = diag(I, R_i^T) (moment in body axes), columns T_j = diag(I, R_j)
// (dphi = R_j dtheta, omega = R_j omega_body); a rotation at fixed omega_body
// turns the world omega too, d omega = -[omega]x R_j dtheta, which brings
// C's rotation columns into K. The moment's own turn, d(R_i^T M_i) =
// [R_i^T M_i]x dtheta_i, is added once per body by load_jacobian.
class ToVelocityCoordinates : public JacobianSink {
 public:
  ToVelocityCoordinates(const Model& m, const BodyKin* kin, JacobianSink& out) : m_(m), kin_(kin), out_(out) {}
  void add(int i, int j, const Mat6& K, const Mat6& C) override {
    if (!m_.bodies[i].dynamic() || !m_.bodies[j].dynamic()) return;
    const Mat3& Ri = kin_[i].R;
    const Mat3& Rj = kin_[j].R;
    Mat6 Ku = K, Cu = C;
    Ku.rightCols<3>() = K.rightCols<3>() * Rj - C.rightCols<3>() * skew(kin_[j].w) * Rj;
    Cu.rightCols<3>() = C.rightCols<3>() * Rj;
    Ku.bottomRows<3>() = (Ri.transpose() * Ku.bottomRows<3>()).eval();
    Cu.bottomRows<3>() = (Ri.transpose() * Cu.bottomRows<3>()).eval();
    out_.add(i, j, Ku, Cu);
  }

 private:
  const Model& m_;
  const BodyKin* kin_;
  JacobianSink& out_;
};
}  // namespace

void System::load_jacobian(double t, const double* y, JacobianSink& out) { load_blocks(t, y, nullptr, false, out); }

void System::load_all_jacobians(double t, const double* y, const double* lambda, JacobianSink& out) {
  load_blocks(t, y, lambda, true, out);
}

void System::load_blocks(double t, const double* y, const double* lambda, bool all, JacobianSink& out) {
  kinematics(t, y);
  const EvalContext ctx = context(t);
  for (BodyLoad& l : jac_loads_) l = BodyLoad{};
  Loads loads(jac_loads_.data());
  ToVelocityCoordinates conv(model_, ws_.kin.data(), out);
  BlockSum& sum = *block_sum_;  // world blocks, converted once per pair of bodies (flush)
  sum.begin(conv);
  for (int e : analytic_elements_) {
    const ForceElement& f = *model_.forces[e];
    f.apply(ctx, loads, ws_.outputs.data() + model_.force_output_offset[e]);  // their moments, below
    f.jacobian(ctx, sum);
  }
  if (all) {
    local_->set_kinematics(ws_.kin.data(), stage_start(), ctx.history);
    for (int e : local_elements_) local_->element(e, t, gravity_scale_, sum, jac_loads_.data());
    if (constraints_) {
      constraints_->evaluate(ctx);
      jac_lambda_.resize(constraints_->rows());
      for (int k = 0; k < constraints_->rows(); ++k) jac_lambda_[k] = constraints_->row_enabled(k) ? lambda[k] : 0.0;
      for (int c = 0; c < constraints_->constraint_count(); ++c)
        if (constraints_->enabled(c))
          local_->constraint(c, t, jac_lambda_.data() + constraints_->row_offset(c), sum, jac_loads_.data());
    }
    if (has_added_mass()) compute_added_mass(t, false, false, true);
  }
  sum.flush();
  // The turn of each rigid body's moment into its axes, d(R^T M) = [R^T M]x dtheta.
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    if (model_.bodies[i].kind != BodyKind::Rigid || jac_loads_[i].moment.isZero(0)) continue;
    Mat6 K = Mat6::Zero();
    K.bottomRightCorner<3, 3>() = skew(ws_.kin[i].R.transpose() * jac_loads_[i].moment);
    out.add(int(i), int(i), K, Mat6::Zero());
  }
}

namespace {
// The inverse of a 6x6 mass matrix [A B; C D] by its 3x3 blocks and the
// Schur complement S = D - C A^-1 B (both positive definite for a mass
// matrix): closed-form 3x3 inverses, about a quarter of the cost of Eigen's
// general 6x6 inverse (an LU with dynamic-size triangular solves).
Mat6 block_inverse(const Mat6& M) {
  const Mat3 Ai = M.topLeftCorner<3, 3>().inverse();
  const Mat3 B = M.topRightCorner<3, 3>(), C = M.bottomLeftCorner<3, 3>();
  const Mat3 AiB = Ai * B, CAi = C * Ai;
  const Mat3 Si = (M.bottomRightCorner<3, 3>() - C * AiB).inverse();
  Mat6 X;
  X.topRightCorner<3, 3>() = -AiB * Si;
  X.bottomLeftCorner<3, 3>() = -Si * CAi;
  X.topLeftCorner<3, 3>() = Ai - X.topRightCorner<3, 3>() * CAi;
  X.bottomRightCorner<3, 3>() = Si;
  return X;
}
}  // namespace

// M + Ma in velocity coordinates (v world, omega body): T^T Ma T with
// T = diag(I, R), since the world angular acceleration is R omega_body'.
void System::compute_added_mass(double t, bool invert, bool jointed_only, bool blocks) {
  std::fill(added_used_.begin(), added_used_.end(), 0);
  std::fill(unformed_.begin(), unformed_.end(), 0);
  const EvalContext ctx = context(t);
  AddedMass am(added_world_.data(), added_body_.data(), added_used_.data());
  for (const ForceElement* e : added_elements_) e->added_mass(ctx, am);
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
    const BodyDef& body = model_.bodies[b];
    if (!added_used_[b] || !body.dynamic()) {
      added_used_[b] = 0;
      continue;
    }
    const Mat3& R = ws_.kin[b].R;
    const bool rigid = body.kind == BodyKind::Rigid;
    // Au = T^T A T in velocity coordinates; a point mass uses its top-left block only.
    Mat6& Au = added_u_[b];
    const bool world = added_used_[b] & AddedMass::kWorld, in_body = added_used_[b] & AddedMass::kBody;
    // A block in body axes alone needs no Au for a residual's product
    // (add_added_mass_times takes it in body axes): two rotations of vectors
    // instead of four 3x3 products, a twentieth of a line's run.
    const bool inverse = invert && (!jointed_only || jointed_[b]);
    if (in_body && !world && !blocks && !inverse) {
      unformed_[b] = 1;
      continue;
    }
    if (world) {  // world axes: T = diag(I, R)
      const Mat6& A = added_world_[b];
      Au.topLeftCorner<3, 3>() = A.topLeftCorner<3, 3>();
      if (rigid) {
        Au.topRightCorner<3, 3>() = A.topRightCorner<3, 3>() * R;
        Au.bottomLeftCorner<3, 3>() = R.transpose() * A.bottomLeftCorner<3, 3>();
        Au.bottomRightCorner<3, 3>() = R.transpose() * A.bottomRightCorner<3, 3>() * R;
      }
    }
    if (in_body) {  // body axes: T = diag(R^T, I)
      const Mat6& A = added_body_[b];
      const Mat3 tl = R * A.topLeftCorner<3, 3>() * R.transpose();
      if (world) {
        Au.topLeftCorner<3, 3>() += tl;
        if (rigid) {
          Au.topRightCorner<3, 3>() += R * A.topRightCorner<3, 3>();
          Au.bottomLeftCorner<3, 3>() += A.bottomLeftCorner<3, 3>() * R.transpose();
          Au.bottomRightCorner<3, 3>() += A.bottomRightCorner<3, 3>();
        }
      } else {
        Au.topLeftCorner<3, 3>() = tl;
        if (rigid) {
          Au.topRightCorner<3, 3>() = R * A.topRightCorner<3, 3>();
          Au.bottomLeftCorner<3, 3>() = A.bottomLeftCorner<3, 3>() * R.transpose();
          Au.bottomRightCorner<3, 3>() = A.bottomRightCorner<3, 3>();
        }
      }
    }
    // The 6x6 inverses were most of an implicit residual's cost, and after
    // each generalized_alpha step a sixth of it for a line of which two
    // bodies have joints.
    if (!inverse) continue;
    Mat6 M = Au;
    M.topLeftCorner<3, 3>().diagonal().array() += body.mass;
    if (rigid) M.bottomRightCorner<3, 3>() += body.inertia;
    if (body.kind == BodyKind::Rigid) {
      minv_[b] = block_inverse(M);
    } else {
      minv_[b].setZero();
      minv_[b].topLeftCorner<3, 3>() = M.topLeftCorner<3, 3>().inverse();
    }
  }
  // Which bodies minv_ holds, for the constraint solver (copied in place: it keeps the pointer).
  if (invert)
    for (std::size_t b = 0; b < minv_used_.size(); ++b) minv_used_[b] = added_used_[b] && (!jointed_only || jointed_[b]);
}

void System::add_added_mass_times(const double* acc, double* r) const {
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
    if (!added_used_.size() || !added_used_[b]) continue;
    const int o = uoff_[b], n = model_.bodies[b].kind == BodyKind::Rigid ? 6 : 3;
    if (unformed_[b]) {  // Au = T^T A T with T = diag(R^T, I): R (A (R^T a, alpha))
      const Mat3& R = ws_.kin[b].R;
      const Mat6& A = added_body_[b];
      const Vec3 a = R.transpose() * Vec3(acc[o], acc[o + 1], acc[o + 2]);
      if (n == 3) {
        const Vec3 f = R * (A.topLeftCorner<3, 3>() * a);
        for (int i = 0; i < 3; ++i) r[o + i] += f[i];
        continue;
      }
      const Vec3 al(acc[o + 3], acc[o + 4], acc[o + 5]);
      const Vec3 f = R * (A.topLeftCorner<3, 3>() * a + A.topRightCorner<3, 3>() * al);
      const Vec3 m = A.bottomLeftCorner<3, 3>() * a + A.bottomRightCorner<3, 3>() * al;
      for (int i = 0; i < 3; ++i) r[o + i] += f[i], r[o + 3 + i] += m[i];
      continue;
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) r[o + i] += added_u_[b](i, j) * acc[o + j];
  }
}

void System::rhs(double t, const double* y, double* ydot) {
  ++rhs_count_;
  kinematics(t, y);
  apply_loads(t);
  if (has_added_mass()) compute_added_mass(t);
  const EvalContext ctx = context(t);
  // Unconstrained accelerations a0 = M^-1 f (Euler's equations for rotation).
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    BodyKin& k = ws_.kin[i];
    const BodyLoad& L = ws_.loads[i];
    const double* s = y + b.state_offset;
    k.a = L.force / b.mass;
    if (b.kind == BodyKind::Rigid) {
      const Vec3 wb(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
      const Vec3 tau = k.R.transpose() * L.moment;
      k.alpha = b.inertia_inv * (tau - wb.cross(b.inertia * wb));  // body axes until below
    }
    if (has_added_mass() && added_used_[i]) {  // (M + Ma)^-1 (f - gyroscopic terms)
      Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
      f.head<3>() = L.force;
      if (b.kind == BodyKind::Rigid) {
        const Vec3 wb(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
        f.tail<3>() = k.R.transpose() * L.moment - wb.cross(b.inertia * wb);
      }
      const Eigen::Matrix<double, 6, 1> a = minv_[i] * f;
      k.a = a.head<3>();
      if (b.kind == BodyKind::Rigid) k.alpha = a.tail<3>();
    }
  }
  if (has_constraints()) {
    for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
      const BodyDef& b = model_.bodies[i];
      if (!b.dynamic()) continue;
      const int o = velocity_offset(int(i));
      for (int j = 0; j < 3; ++j) acc_[o + j] = ws_.kin[i].a[j];
      if (b.kind == BodyKind::Rigid)
        for (int j = 0; j < 3; ++j) acc_[o + 3 + j] = ws_.kin[i].alpha[j];
    }
    gather_velocities(y);
    constraints_->evaluate(ctx);
    const ConstraintSettings& cs = model_.constraint_settings;
    if (!constraints_->accelerations(u_.data(), acc_.data(), cs.baumgarte_alpha, cs.baumgarte_beta)) {
      constraint_failure_ = "the constraint equations are singular (locked or conflicting joints)";
      std::fill(acc_.begin(), acc_.end(), std::nan(""));
    }
    for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
      const BodyDef& b = model_.bodies[i];
      if (!b.dynamic()) continue;
      const int o = velocity_offset(int(i));
      ws_.kin[i].a = Vec3(acc_[o], acc_[o + 1], acc_[o + 2]);
      if (b.kind == BodyKind::Rigid) ws_.kin[i].alpha = Vec3(acc_[o + 3], acc_[o + 4], acc_[o + 5]);
    }
    const auto& rows = constraints_->row_data();
    const double* lambda = constraints_->lambda().data();
    int row = 0;
    for (std::size_t c = 0; c < model_.constraints.size(); ++c) {
      model_.constraints[c]->outputs(ctx, rows.data() + row, lambda + row,
                                     ws_.outputs.data() + model_.constraint_output_offset[c]);
      row += model_.constraints[c]->rows();
    }
  }
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    BodyKin& k = ws_.kin[i];
    const double* s = y + b.state_offset;
    double* d = ydot + b.state_offset;
    if (b.kind == BodyKind::PointMass) {
      for (int j = 0; j < 3; ++j) d[pl::r + j] = k.v[j], d[pl::v + j] = k.a[j];
      continue;
    }
    const Vec3 wb(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
    const Vec3 wdot = k.alpha;  // body axes
    k.alpha = k.R * wdot;       // world, for outputs and elements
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

void System::normalise_quaternions(double* y) const {
  for (const auto& b : model_.bodies) {
    if (b.kind != BodyKind::Rigid) continue;
    double* p = y + b.state_offset + rl::p;
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (n > 0 && std::isfinite(n))
      for (int j = 0; j < 4; ++j) p[j] /= n;
  }
}

void System::project(double t, double* y) {
  normalise_quaternions(y);
  if (!has_constraints() || !model_.constraint_settings.projection) return;
  const ConstraintSettings& cs = model_.constraint_settings;
  const EvalContext ctx = context(t);  // with the history: a constraint may switch on it (a reel's holds)
  // Positions: Newton steps dq = -M^-1 G^T (G M^-1 G^T)^-1 Phi (mass-weighted, so
  // the correction moves the light bodies most).
  for (int it = 0; it < cs.max_iterations; ++it) {
    kinematics(t, y);
    constraints_->evaluate(ctx);
    if (constraints_->max_abs_phi() <= cs.tolerance) break;
    for (int r = 0; r < constraints_->rows(); ++r) res_[r] = constraints_->row_data()[r].phi;
    if (!constraints_->correction(res_.data(), du_.data())) return;
    displace(y, du_.data(), 1.0);
  }
  // Velocities: du = -M^-1 G^T S^-1 (G u + rate), exact in one step (linear in u).
  kinematics(t, y);
  constraints_->evaluate(ctx);
  gather_velocities(y);
  constraints_->velocity_residual(u_.data(), res_.data());
  if (!constraints_->correction(res_.data(), du_.data())) return;
  for (int i = 0; i < nu_; ++i) u_[i] += du_[i];
  set_velocities(y, u_.data());
}

void System::displace(double* y, const double* dq, double scale) const {
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    const double* d = dq + uoff_[i];
    double* s = y + b.state_offset;
    for (int j = 0; j < 3; ++j) s[j] += scale * d[j];
    if (b.kind != BodyKind::Rigid) continue;
    const Vec3 th = scale * Vec3(d[3], d[4], d[5]);
    const double ang = th.norm();
    const Quat dq_rot = ang > 0 ? Quat(Eigen::AngleAxisd(ang, th / ang)) : Quat::Identity();
    Quat q(s[rl::p], s[rl::p + 1], s[rl::p + 2], s[rl::p + 3]);
    q = (q * dq_rot).normalized();
    s[rl::p] = q.w(), s[rl::p + 1] = q.x(), s[rl::p + 2] = q.y(), s[rl::p + 3] = q.z();
  }
}

void System::get_velocities(const double* y, double* u) const {
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    const double* s = y + b.state_offset;
    double* o = u + uoff_[i];
    const int vo = b.kind == BodyKind::Rigid ? rl::v : pl::v;
    for (int j = 0; j < 3; ++j) o[j] = s[vo + j];
    if (b.kind == BodyKind::Rigid)
      for (int j = 0; j < 3; ++j) o[3 + j] = s[rl::w + j];
  }
}

void System::set_velocities(double* y, const double* u) const {
  for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
    const BodyDef& b = model_.bodies[i];
    if (!b.dynamic()) continue;
    double* s = y + b.state_offset;
    const double* o = u + uoff_[i];
    const int vo = b.kind == BodyKind::Rigid ? rl::v : pl::v;
    for (int j = 0; j < 3; ++j) s[vo + j] = o[j];
    if (b.kind == BodyKind::Rigid)
      for (int j = 0; j < 3; ++j) s[rl::w + j] = o[3 + j];
  }
}

}  // namespace offdyn
