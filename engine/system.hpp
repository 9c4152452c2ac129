// The assembled equations of motion over a Model: M(q) u' = f(t, q, u).
// Owns the Workspace (allocated once); rhs() does not allocate.
#pragma once
#include <string>
#include <vector>

#include <memory>

#include "engine/constraint_solver.hpp"
#include "engine/local_jacobian.hpp"
#include "engine/model.hpp"

namespace offdyn {

struct Workspace {
  std::vector<BodyKin> kin;
  std::vector<BodyLoad> loads;
  std::vector<double> outputs;  // element channels of the last evaluation
  std::vector<double> history;  // the elements' history variables as last committed
};

class System {
 public:
  explicit System(const Model& model);

  int size() const { return model_.state_size; }
  std::vector<double> initial_state() const;
  // ydot = f(t, y). Leaves the kinematics, loads and element outputs of this
  // evaluation in the workspace.
  void rhs(double t, const double* y, double* ydot);
  // After a step: removes quaternion norm drift and, with joints, projects
  // positions and velocities back onto Phi = 0 and Phi' = 0.
  void project(double t, double* y);
  bool has_constraints() const { return constraints_ && constraints_->active(); }
  // Switch functions of all elements (see ForceElement::switches).
  int switch_count() const;
  // The elements' switches come first, then the constraints' (which switch
  // constraint rows on or off, so the DAE itself changes there).
  int force_switch_count() const;
  void switches(double t, const double* y, double* g);
  // Largest |Phi| and |Phi'| at (t, y) (constraint drift).
  std::pair<double, double> constraint_residual(double t, const double* y);
  // Empty if the state is finite and within the divergence limit; otherwise
  // says which body went bad and how.
  // Element faults (ForceElement::fault) at the kinematics of the last
  // evaluation come first.
  std::string check(const double* y) const;
  // Only the element faults, at the time and kinematics of the last evaluation.
  std::string fault() const;
  // Evaluates rhs at (t, y) and writes every column of `channels` into `row`.
  void sample(double t, const double* y, const std::vector<const Channel*>& channels,
              double* row);

  // Statics: generalised forces f(q) per velocity coordinate (force world,
  // moment body axes for rigid bodies) with the current gravity scale.
  // mass_inverse = false skips inverting M + Ma per body (a residual needs
  // only Ma, for add_added_mass_times); the joints' mass-weighted projection
  // then keeps the inverse of the last evaluation that made one.
  void static_forces(double t, const double* y, double* f, bool mass_inverse = true);
  // (M + Ma)^-1 at (t, y) for the projection, after residuals that skipped
  // it: of the bodies with joints only (the projection reads no other).
  void refresh_mass_inverse(double t, const double* y) {
    kinematics(t, y);
    compute_added_mass(t, true, true);
  }
  void set_gravity_scale(double s) { gravity_scale_ = s; }
  // Moves the positions in y by scale * dq, dq in velocity coordinates (dr world;
  // a rotation vector in body axes, applied as q <- q exp(dtheta)).
  void displace(double* y, const double* dq, double scale) const;
  // Velocities (v world, omega body) of y in velocity coordinates, and back.
  void get_velocities(const double* y, double* u) const;
  void set_velocities(double* y, const double* u) const;
  int velocity_size() const { return nu_; }
  int velocity_offset(int body) const { return uoff_[body]; }
  ConstraintSolver* constraint_solver() { return constraints_.get(); }
  // At a stage's start: switches its `release` constraints off and its
  // `engage` ones on. A static stage closes engaged joints over its load
  // steps (their present gap is captured as an offset); a dynamic stage needs
  // them closed. An engaged lock holds where it is (a dynamic stage needs it
  // at rest). Returns an error message, or an empty string.
  std::string begin_stage(const Stage& stage, double t, const double* y);
  // The elements' static notes (ForceElement::static_note) at (t, y) of a
  // static stage; empty outside one.
  std::vector<std::string> static_notes(double t, const double* y);
  // The elements' warnings (ForceElement::warnings) at (t, y) that this
  // System has not passed on before: each element's topic once per run.
  std::vector<std::string> new_warnings(double t, const double* y);
  // Largest distance of a dynamic body's origin from the world origin in y:
  // the model's size, against which the solvers measure joint closure.
  double position_scale(const double* y) const;
  // Fluid added mass (elements with has_added_mass()): whether there is any,
  // and r += Ma u' in velocity coordinates at the last evaluation.
  bool has_added_mass() const { return !added_elements_.empty(); }
  void add_added_mass_times(const double* acc, double* r) const;
  void update_kinematics(double t, const double* y) { kinematics(t, y); }
  // Analytic Jacobians (ForceElement::has_jacobian). While skip_analytic is
  // on, static_forces and rhs leave the loads of those elements out: an
  // implicit solver differences the rest and adds load_jacobian(), which
  // gives the derivatives of the left-out loads f at (t, y) in the solvers'
  // coordinates: K = df/ddq (dq as displace() takes it) at fixed velocity
  // coordinates, C = df/du (v world, omega body), per (body i, body j), f as
  // static_forces (force world, moment body axes). Each call of out.add is
  // one element's blocks or one body's term from its moment in body axes.
  bool has_analytic_jacobians() const { return !analytic_elements_.empty(); }
  void skip_analytic(bool on) { skip_analytic_ = on; }
  void load_jacobian(double t, const double* y, JacobianSink& out);
  // Every element's and joint's blocks, so that an implicit solver needs no
  // differences of its own residuals but for its inertia terms (which it
  // adds itself): the analytic blocks of load_jacobian, the other elements'
  // by element-local differences (LocalDifferences), and the joints'
  // reactions -G^T lambda likewise (lambda: the multipliers of the
  // constraint rows; those of switched-off rows are ignored). Leaves the
  // kinematics, the constraint rows and the added mass at (t, y).
  void load_all_jacobians(double t, const double* y, const double* lambda, JacobianSink& out);
  // Ma of body b in velocity coordinates at the last evaluation; nullptr where it has none.
  const Mat6* added_mass_block(int b) const {
    return !added_used_.empty() && added_used_[b] && !unformed_[b] ? &added_u_[b] : nullptr;
  }

  // History variables (ForceElement::history_size). commit: the step to
  // (t, y) is accepted (or a static load step converged there): each element
  // with history updates it from that state. The solvers call it once per
  // accepted step, after its checks; never for a rejected step or inside a
  // Newton iteration. reset_history: their values at (t, y), the start of a
  // run (the constructor calls it at the initial state).
  void commit(double t, const double* y);
  void reset_history(double t, const double* y);
  bool has_history() const { return model_.history_size > 0; }
  // As last committed, and set back to such values (a resumed run's checkpoint).
  const std::vector<double>& history() const { return ws_.history; }
  void set_history(const std::vector<double>& h) {
    if (h.size() == ws_.history.size()) ws_.history = h;
  }
  // The context the elements are evaluated in at time t: the kinematics of
  // the last evaluation, the gravity scale, the stage start and the history.
  EvalContext context(double t) const {
    EvalContext ctx(t, ws_.kin.data());
    ctx.gravity_scale = gravity_scale_;
    ctx.stage_start = stage_start();
    ctx.history = ws_.history.empty() ? nullptr : ws_.history.data();
    return ctx;
  }

  const Model& model() const { return model_; }
  const Workspace& workspace() const { return ws_; }
  long rhs_count() const { return rhs_count_; }

 private:
  void kinematics(double t, const double* y);
  void apply_loads(double t);
  void gather_velocities(const double* y);
  // invert: also (M + Ma)^-1 per body (of the bodies with joints only, with
  // jointed_only); blocks: Au of every body (else a body with a block in body
  // axes alone, and no inverse asked for it, keeps only that: unformed_).
  void compute_added_mass(double t, bool invert = true, bool jointed_only = false, bool blocks = false);
  void load_blocks(double t, const double* y, const double* lambda, bool all, JacobianSink& out);
  void normalise_quaternions(double* y) const;
  const Model& model_;
  std::unique_ptr<ConstraintSolver> constraints_;
  std::vector<double> u_, acc_, du_, res_;  // velocity-space scratch
  std::string constraint_failure_;
  Workspace ws_;
  std::vector<double> ydot_scratch_;
  long rhs_count_ = 0;
  double gravity_scale_ = 1.0;
  double kin_t_ = 0;  // time of the last kinematics (fault() asks the elements there)
  std::vector<int> uoff_;
  int nu_ = 0;
  // Added mass: elements that have it; per body the world block, whether it
  // is used, the block in velocity coordinates and the inverse of M + Ma.
  std::vector<const ForceElement*> added_elements_;
  std::vector<Mat6> added_world_, added_body_, added_u_, minv_;  // AddedMass blocks: world, body axes
  std::vector<char> added_used_;
  std::vector<char> minv_used_;  // added_used_ of the last evaluation that inverted (minv_)
  std::vector<char> jointed_;    // per body: in a constraint row
  std::vector<char> unformed_;   // per body: Au not formed at the last evaluation (compute_added_mass)
  std::vector<int> analytic_elements_;  // indices into model_.forces
  std::vector<int> local_elements_;     // the others
  std::vector<BodyLoad> jac_loads_;     // the loads of the elements in load_blocks
  std::unique_ptr<LocalDifferences> local_;
  std::unique_ptr<BlockSum> block_sum_;
  std::vector<double> jac_lambda_;      // load_all_jacobians' multipliers, switched-off rows zero
  bool skip_analytic_ = false;  // apply_loads leaves out the elements with analytic Jacobians
  // The kinematics at the start of the present stage, when it is static
  // (EvalContext::stage_start); in_static_stage_ false in a dynamic one.
  std::vector<BodyKin> stage_start_kin_;
  bool in_static_stage_ = false;
  std::vector<std::pair<int, int>> warned_;  // (element, topic) passed on by new_warnings
  const BodyKin* stage_start() const { return in_static_stage_ ? stage_start_kin_.data() : nullptr; }
};

}  // namespace offdyn
