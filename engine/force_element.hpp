// The force-element interface (after MBDyn/Chrono elements that load
// residuals): an element reads the kinematics of the bodies it attaches to
// and adds wrenches; it writes its output channels into a slot of the
// workspace. Elements are immutable parts of the Model: apply() is const and
// must not allocate.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "engine/body.hpp"

namespace offdyn {

struct ChannelSpec {
  std::string quantity;  // "tension", "force", ...
  int size = 1;          // 1 scalar, 3 vector
  std::string unit;
  std::string doc;
  bool along = false;  // one value per entry of range_abscissa() (goes into ranges.csv)
  bool indexed = false;  // components are numbered .0 .1 ... even when there are 3 (not a vector x y z)
};

class EvalContext {
 public:
  EvalContext(double t, const BodyKin* kin) : t(t), kin_(kin) {}
  const BodyKin& body(int i) const { return kin_[i]; }
  Vec3 position(const PointRef& p) const { return kin_[p.body].r + kin_[p.body].R * p.local; }
  Vec3 velocity(const PointRef& p) const {
    const BodyKin& k = kin_[p.body];
    return k.v + k.w.cross(k.R * p.local);
  }
  // Velocity of the material point of body `b` that is at world position x.
  Vec3 velocity_at(int b, const Vec3& x) const {
    const BodyKin& k = kin_[b];
    return k.v + k.w.cross(x - k.r);
  }
  const double t;
  // Fraction of gravity applied (static load stepping ramps it from 0 to 1);
  // elements with weight-like loads (buoyancy) scale them by it too.
  double gravity_scale = 1.0;
  // In a static stage (one run_stages began with System::begin_stage): the
  // kinematics of every body when the stage started, so that an element can
  // measure displacements since then (a contact's sticking friction);
  // nullptr in dynamic stages and outside stages.
  const BodyKin* stage_start = nullptr;
  // The elements' history (internal) variables as last committed
  // (ForceElement::history_size); an element reads its own at
  // history + history_offset. Null where the model has none.
  const double* history = nullptr;

 private:
  const BodyKin* kin_;
};

class Loads {
 public:
  explicit Loads(BodyLoad* loads) : loads_(loads) {}
  // Force F (world) acting at world point x of body b.
  void force_at(int b, const Vec3& F, const Vec3& x, const Vec3& body_origin) {
    loads_[b].force += F;
    loads_[b].moment += (x - body_origin).cross(F);
  }
  void moment(int b, const Vec3& M) { loads_[b].moment += M; }

 private:
  BodyLoad* loads_;
};

using Mat6 = Eigen::Matrix<double, 6, 6>;

// Added mass that elements put into the mass matrix (not as a force): per
// body a 6x6 block in world axes about the body origin, acting on
// (acceleration of the origin, angular acceleration).
class AddedMass {
 public:
  AddedMass(Mat6* blocks, Mat6* body_blocks, char* used) : blocks_(blocks), body_blocks_(body_blocks), used_(used) {}
  // A translational added mass A (world, 3x3) at world point x of body b,
  // whose origin is at `origin`: the force on the point is -A (a + alpha x d).
  void add_at(int b, const Mat3& A, const Vec3& x, const Vec3& origin) {
    const Mat3 D = skew(x - origin);
    Mat6& M = world(b);
    M.topLeftCorner<3, 3>() += A;
    M.topRightCorner<3, 3>() -= A * D;
    M.bottomLeftCorner<3, 3>() += D * A;
    M.bottomRightCorner<3, 3>() -= D * A * D;
  }
  // A whole block (world axes, about the body origin).
  void add(int b, const Mat6& M) { world(b) += M; }
  // A whole block in body b's axes (acting on the acceleration of its origin
  // and its angular acceleration, both in body axes). An element whose added
  // mass is fixed in the body (a submerged cylinder) computes it once and
  // adds it here: the system turns it into velocity coordinates with two
  // rotations instead of the fourteen 3x3 products of the world path.
  void add_body(int b, const Mat6& M) {
    if (used_[b] & kBody) {
      body_blocks_[b] += M;
    } else {
      body_blocks_[b] = M;
      used_[b] |= kBody;
    }
  }
  static constexpr char kWorld = 1, kBody = 2;

 private:
  // The blocks are zeroed on first use in an evaluation, not all up front
  // (zeroing every body's blocks was most of the cost of a line's added mass).
  Mat6& world(int b) {
    if (!(used_[b] & kWorld)) blocks_[b].setZero(), used_[b] |= kWorld;
    return blocks_[b];
  }
  Mat6* blocks_;
  Mat6* body_blocks_;
  char* used_;
};

// A spring of the element for the time-step advice: stiffness k (N/m, or
// N m/rad when rotational) and damping c between two bodies.
struct StiffnessEstimate {
  double k = 0, c = 0;
  int body_a = 0, body_b = 0;
  bool rotational = false;
};

// Receives the derivatives of an element's loads (ForceElement::jacobian),
// one pair of 6x6 blocks per (loaded body i, body j whose state it reads):
//   K = d(F_i, M_i) / d(dr_j, dphi_j)   at fixed v_j and omega_j (world),
//   C = d(F_i, M_i) / d(v_j, omega_j),
// all in world axes: F_i the force, M_i the moment about body i's origin (as
// Loads adds them), dr_j a translation of body j, dphi_j a small rotation of
// body j about its origin (R_j <- exp([dphi_j]x) R_j), v_j the velocity of
// its origin and omega_j its angular velocity. Blocks of one (i, j) may come
// in several calls: they are summed. For a point mass only the force rows
// and translation columns are used. System::load_jacobian turns the blocks
// into the solvers' velocity coordinates (moments and rotations in body axes).
class JacobianSink {
 public:
  virtual void add(int body_i, int body_j, const Mat6& K, const Mat6& C) = 0;

 protected:
  ~JacobianSink() = default;
};

// An element as the VTK series draws it (engine/vtk_series.hpp): a polyline
// through world points, with values at the points and per segment, in the
// series' block `group` ("lines", "ropes").
struct ElementDrawing {
  std::string group;
  std::vector<Vec3> points;
  std::vector<std::pair<std::string, std::vector<double>>> point_values;    // one value per point
  std::vector<std::pair<std::string, std::vector<double>>> segment_values;  // one per segment
  bool covers_bodies = false;  // it draws its bodies (a line's elements): they are not drawn again
};

class ForceElement {
 public:
  virtual ~ForceElement() = default;
  virtual void apply(const EvalContext& ctx, Loads& loads, double* out) const = 0;
  // Output channels in the order apply() writes them into `out`.
  virtual std::vector<ChannelSpec> channels() const = 0;
  // Bodies whose state the element reads (sparsity for implicit solvers).
  virtual std::vector<int> bodies() const = 0;
  // The groups of bodies whose loads depend on each other's state; default
  // one group of all of bodies(). An assembly whose parts couple only
  // locally (a line: each SDE joins two neighbours) lists them, so that the
  // Jacobians of the implicit solvers stay banded instead of dense.
  virtual std::vector<std::vector<int>> coupled_bodies() const { return {bodies()}; }
  // Switch functions whose sign changes where the element's law has a kink
  // (slack/taut, contact made/lost, gap closed/open): idas finds their roots
  // so that no step straddles a kink.
  virtual int switch_count() const { return 0; }
  virtual void switches(const EvalContext& ctx, double* g) const {}
  // Fluid added mass: elements that have it say so and add it in added_mass().
  virtual bool has_added_mass() const { return false; }
  virtual void added_mass(const EvalContext& ctx, AddedMass& m) const {}
  // Elements with values along a length (a line): the abscissa (arc length)
  // of each entry of their array channels, which go into ranges.csv.
  virtual std::vector<double> range_abscissa() const { return {}; }
  // Analytic Jacobian: elements that provide one say so and add, in
  // jacobian(), the exact derivatives of the loads apply() adds at the same
  // state (see JacobianSink). The implicit solvers (static,
  // generalized_alpha) then take them instead of finite differences and
  // leave the element out of their coloured differences. A piecewise law
  // gives the derivative of the branch apply() is on.
  virtual bool has_jacobian() const { return false; }
  virtual void jacobian(const EvalContext& ctx, JacobianSink& sink) const {}
  // Its stiffest springs, for the stability limit of explicit solvers (none by default).
  virtual std::vector<StiffnessEstimate> stiffness() const { return {}; }
  // The same at a state of the run, for the explicit solvers' step-stability
  // watch (engine/stability.hpp); elements whose stiffness changes during a
  // run (a rope hauled in: EA/L) give it here. Default: stiffness().
  virtual std::vector<StiffnessEstimate> stiffness_at(const EvalContext& ctx) const { return stiffness(); }
  // A state outside the element's law (a rope hauled in to its floor, a line
  // paid out past its stored pipe): a message naming the element and the
  // time, else empty. System::check asks after every step, so the run stops
  // there with exit 3 and keeps its results.
  virtual std::string fault(const EvalContext& ctx) const { return {}; }
  // At the end of a static stage (ctx.stage_start set): what the element has
  // to say about its state there (a contact point whose friction is at its
  // limit, so that it slides), else empty. run_stages adds it to a converged
  // stage's notes and to a failed stage's message.
  virtual std::string static_note(const EvalContext& ctx) const { return {}; }
  // A doubtful result that does not stop the run (a surrogate network
  // evaluated outside the range it was trained on): (topic, message) pairs
  // from the element's history as last committed and the state of ctx (in a
  // static stage, ctx.stage_start set: its equilibrium). run_stages asks
  // after every stage; System::new_warnings passes each topic of an element
  // on once per run, into the stage's warnings (stderr, summary.json; a
  // failure under --strict). The topic is the element's own numbering.
  virtual std::vector<std::pair<int, std::string>> warnings(const EvalContext& ctx) const { return {}; }
  // History (internal) variables: state that an element carries from step to
  // step besides the bodies' (a plastic curvature, a drum's turns counted
  // past +-pi). apply() reads them (ctx.history + history_offset) but never
  // writes them: they change only in commit(), which the solvers call once
  // per accepted step and per converged static load step, never inside a
  // rejected step or a Newton iteration (System::commit). init_history()
  // gives their values at the initial state.
  virtual int history_size() const { return 0; }
  virtual void init_history(const EvalContext& ctx, double* h) const {}
  virtual void commit(const EvalContext& ctx, double* h) const {}
  int history_offset = 0;  // into the history array, set by the model's layout
  // Its drawing at a state, for the VTK series: `out` holds what apply()
  // wrote there. False (the default): the element is not drawn.
  virtual bool draw(const EvalContext& ctx, const double* out, ElementDrawing& d) const { return false; }
  // A slender element's axis (a line's, a beam's), for elements that act on
  // whichever part of it is near them (a roller): the axis is the chain of
  // segments from a to b, each between two material points (of one body for a
  // line's rigid element, of two node bodies for a beam element). A load at
  // the fraction u of a segment goes (1 - u) to a and u to b. Empty: not
  // slender. axis_radius() is the section's outer radius (contact surface).
  struct AxisSegment {
    PointRef a, b;
  };
  virtual std::vector<AxisSegment> axis_segments() const { return {}; }
  virtual double axis_radius() const { return 0; }

  std::string name;
  std::string type;
  std::string pointer;
};

// Helper for elements: applies F at point p (of body p.body) and -F at q.
void apply_pair(const EvalContext& ctx, Loads& loads, const PointRef& on, const Vec3& F_on,
                const Vec3& x_on, const PointRef& other, const Vec3& x_other);

}  // namespace offdyn
