// Element-local finite differences (as Chrono's elements fall back to
// numerical derivatives of their own loads): the JacobianSink blocks of a
// force element without analytic derivatives, and of a joint's reaction
// -G^T lambda, by moving the kinematics of one of the element's own bodies
// at a time and evaluating that element alone: 12 evaluations of that
// element per body it reads, instead of whole-model residuals per coloured
// column of an implicit solver's matrix; and the blocks come as stiffness
// and damping apart, which the solvers weigh by the step themselves. (Used
// for contact, ropes, shock absorbers and the joints; a line's elements all
// have analytic blocks.)
#pragma once
#include <vector>

#include "engine/constraint.hpp"
#include "engine/model.hpp"

namespace offdyn {

class LocalDifferences {
 public:
  explicit LocalDifferences(const Model& model);
  // The kinematics (all bodies) that the next calls take derivatives at,
  // and those at the start of a static stage (EvalContext::stage_start).
  void set_kinematics(const BodyKin* kin, const BodyKin* stage_start = nullptr, const double* history = nullptr);
  // Element e (model.forces[e]): its blocks go to sink, its loads at the
  // kinematics are added to base (per body).
  void element(int e, double t, double gravity_scale, JacobianSink& sink, BodyLoad* base);
  // Constraint c (model.constraints[c]) with the multipliers lambda of its
  // rows: the stiffness blocks of its reaction -G^T lambda (forces and
  // moments about the body origins, world) on its dynamic bodies; damping
  // blocks are zero (G depends on the positions only). Its reaction at the
  // kinematics is added to base.
  void constraint(int c, double t, const double* lambda, JacobianSink& sink, BodyLoad* base);

  // Steps: translations 1e-8 of the body's distance from the origin (at
  // least 1e-8 m; the round-off of a point's position is ~1e-16 of that),
  // rotations 1e-7 rad, velocities 1e-7 of their size (at least 1e-7).
  static constexpr double kTranslation = 1e-8, kRotation = 1e-7, kVelocity = 1e-7;

 private:
  const BodyKin* stage_start_ = nullptr;
  const double* history_ = nullptr;  // the elements' history variables (EvalContext::history)
  // The loads of one element or joint at kin_, added into loads_.
  using Evaluate = void (LocalDifferences::*)(int, double, double, const double*);
  struct Plan {
    std::vector<int> bodies;   // dynamic bodies whose state it reads
    std::vector<char> couple;  // couple[a * n + b]: bodies[a]'s loads depend on bodies[b] (coupled_bodies)
  };
  void differences(const Plan& p, int which, double t, double g, const double* lambda, Evaluate eval,
                   bool velocities, JacobianSink& sink, BodyLoad* base);
  void apply_element(int e, double t, double g, const double* lambda);
  void apply_constraint(int c, double t, double g, const double* lambda);

  const Model& model_;
  std::vector<Plan> element_plans_, constraint_plans_;
  std::vector<BodyKin> kin_;     // a copy of the kinematics, moved one body at a time
  std::vector<BodyLoad> loads_;  // the loads of one evaluation (only the plan's bodies are read)
  std::vector<Vec3> base_force_, base_moment_;  // per plan body, at the unmoved kinematics
  std::vector<Mat6> K_, C_;                     // per plan body, the blocks of the body moved
  std::vector<double> outputs_;  // channel scratch (the element writes at its own offset)
  std::vector<ConstraintRow> rows_;
  Mat3 turn_[3];  // exp of kRotation about x, y, z
};

// Sums the blocks of one evaluation per pair of bodies (i, j) before passing
// them on (flush): a line's body gets its Morison, seabed and up to four SDE
// blocks on the diagonal, and turning each sum into the solvers'
// coordinates and adding it into the matrix once per pair instead of once
// per element made a line's iteration matrix about half as costly. The pairs
// are those within every element's coupled_bodies() groups and every joint;
// a block of another pair is passed on at once.
class BlockSum : public JacobianSink {
 public:
  explicit BlockSum(const Model& model);
  void begin(JacobianSink& out);  // empties the sums; out takes the blocks of unknown pairs and flush()'s
  void add(int i, int j, const Mat6& K, const Mat6& C) override;
  void flush();  // each pair's sum once, in the order first added

 private:
  std::vector<std::vector<std::pair<int, int>>> slots_;  // per body i: (j, slot)
  std::vector<std::pair<int, int>> pair_;                // per slot: (i, j)
  std::vector<Mat6> K_, C_;
  std::vector<char> used_;
  std::vector<int> order_;  // slots used since begin()
  JacobianSink* out_ = nullptr;
};

}  // namespace offdyn
