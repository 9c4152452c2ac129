// `idas`: SUNDIALS IDAS (variable-order, variable-step BDF) on the
// stabilised index-2 form of Gear, Gupta and Leimkuhler (GGL, 1985). The
// unknowns are Y = [y, lambda, mu]: y is the engine's state (per rigid body
// r, the quaternion p, v world, omega body axes; per point mass r, v), lambda
// the joints' multipliers and mu the GGL multipliers, one of each per
// constraint row. With u the velocities (v, omega) and G the constraint
// Jacobian in those coordinates (Phi' = G u + rate), the residual is
//   r' - (v + [G^T mu]_v) = 0,
//   p' - 1/2 p (x) (0, omega + [G^T mu]_omega) = 0   (the quaternion rate of u + G^T mu),
//   M u' + (0, omega x I omega) - f(t, q, u) + G^T lambda = 0   (+ fluid added mass Ma u'),
//   G u + rate = 0   (one equation per row, in lambda's slot),
//   Phi(q, t) = 0    (in mu's slot).
// Since Phi' = G (u + G^T mu) + rate, the exact solution has mu = 0; mu is
// what lets positions satisfy Phi = 0 and velocities G u + rate = 0 at once,
// so neither drifts (both are held at the Newton tolerance every step).
// lambda and mu are algebraic (IDASetId) and excluded from the error test
// (IDASetSuppressAlg) and from the Newton test (weights_cb). Redundant
// joint rows are taken out at the start (engine/redundant_rows.cpp).
//
// Consistent start: q and u are projected onto Phi = 0 and G u + rate = 0
// (mass-weighted, like System::project), then IDACalcIC(IDA_YA_YDP_INIT)
// computes lambda, mu and (q', u') with q and u held. IDACalcIC handles
// index-1 systems only: the index-2 rows of the GGL form do not contain
// any of the unknowns it solves for. For the IDACalcIC call only, those two
// rows are replaced by their derivatives, G u' - gamma = 0 (the acceleration
// constraint, which determines lambda) and G w(q') + rate = 0, w(q') the
// velocity the position rate implies (which determines mu = 0); then the
// residual reverts to the GGL rows and IDAS restarts from the result.
//
// The iteration matrix dF/dY + cj dF/dY' is sparse: the columns of the
// bodies' states come from coloured finite differences of the whole
// residual (y and y' perturbed together), coloured from the element-body
// and joint-body graph; the multiplier columns are analytic (G^T and the
// quaternion map of G^T). KLU factorises it (solvers/idas_residual.cpp).
// Root finding on the elements' switch functions stops steps at every kink
// (rope slack/taut, contact made/lost, clearance closed/open), with a
// hysteresis band so that a switch held on its threshold does not chatter.
#include "solvers/idas.hpp"

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "engine/integrator.hpp"
#include "solvers/idas_residual.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {
namespace {

namespace rl = rigid_layout;
namespace pl = point_layout;
using ggl::GglResidual;

// IDAS user data: the residual and, for the switch functions, the System.
struct UserData {
  GglResidual* res;
  System* sys;
  void* mem;
  int ns;               // differential unknowns (the state y); lambda and mu follow
  double rtol, atol;
  bool ic;              // inside IDACalcIC
  const double* shift;  // per element switch: the hysteresis offset (see Idas::integrate); nullptr: none
  int nshift;
};

int residual_cb(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto* d = static_cast<UserData*>(user);
  return d->res->residual(t, NV_DATA_S(yy), NV_DATA_S(yp), NV_DATA_S(rr)) ? 0 : 1;  // 1: IDAS retries smaller
}

int jacobian_cb(sunrealtype t, sunrealtype cj, N_Vector yy, N_Vector yp, N_Vector, SUNMatrix A, void* user,
                N_Vector, N_Vector, N_Vector) {
  auto* d = static_cast<UserData*>(user);
  return d->res->jacobian(t, cj, NV_DATA_S(yy), NV_DATA_S(yp), A) ? 0 : 1;
}

int roots_cb(sunrealtype t, N_Vector yy, N_Vector, sunrealtype* g, void* user) {
  auto* d = static_cast<UserData*>(user);
  d->sys->switches(t, NV_DATA_S(yy), g);  // y is the head of Y
  if (d->shift)
    for (int k = 0; k < d->nshift; ++k) g[k] += d->shift[k];
  return 0;
}

// Error weights 1 / (rtol |Y_i| + atol). lambda and mu are index-2
// variables: a Newton correction of them is O(1/h) times the corrections of
// q and u it comes with (mu ~ Phi / h: round-off in Phi alone gives mu ~
// 1e-16 / h). They are left out of the Newton convergence test (weight
// 1e-20 of the plain one: IDAS wants positive weights), as they are out of
// the error test (IDASetSuppressAlg): their errors reach q and u through
// h G^T mu and h M^-1 G^T lambda, which are tested, so Newton still
// converges on them at the scale h (the scaling of index-2 variables by h
// of Brenan, Campbell & Petzold, sec. 5.4). Scaling their weights by h
// directly does not work with IDAS: it computes the weights once per
// accepted step, so after error-test failures that cut h (by 4, repeatedly)
// the multipliers kept the weights of the step that failed, up to 4^k too
// strict, and Andrews' mechanism (tests/test_andrews.cpp) failed with
// IDA_CONV_FAIL at |h| = 1e-14. IDACalcIC solves an index-1 system for
// them and q', u': there they are tested, at 1e-3 of the weight of the
// state, since the first step's Newton iteration corrects them anyway and
// the full weight asked for more than the round-off of that system allows
// at tight tolerances (Andrews at rtol 1e-11, atol 1e-13: a line search
// failure in IDACalcIC).
int weights_cb(N_Vector yy, N_Vector ewt, void* user) {
  auto* d = static_cast<UserData*>(user);
  const double* y = NV_DATA_S(yy);
  double* w = NV_DATA_S(ewt);
  const double scale = d->ic ? 1e-3 : 1e-20;
  const int n = int(NV_LENGTH_S(yy));
  for (int i = 0; i < n; ++i) w[i] = (i < d->ns ? 1.0 : scale) / (d->rtol * std::abs(y[i]) + d->atol);
  return 0;
}

// Moves y onto Phi = 0 (mass-weighted Newton steps, as System::project) and
// G u + rate = 0 (one linear correction), whatever the scene's projection setting.
std::string project_start(System& sys, double t, double* y) {
  ConstraintSolver* cs = sys.constraint_solver();
  const int m = cs->rows(), nu = sys.velocity_size();
  std::vector<double> r(m), du(nu), u(nu);
  const double tol = sys.model().constraint_settings.tolerance;
  double last = HUGE_VAL;
  for (int it = 0; it < 25; ++it) {
    sys.update_kinematics(t, y);
    cs->evaluate(sys.context(t));
    const double phi = cs->max_abs_phi();
    if (phi <= tol || phi >= last) break;  // closed, or at the round-off level
    last = phi;
    for (int k = 0; k < m; ++k) r[k] = cs->row_data()[k].phi;
    if (!cs->correction(r.data(), du.data())) return "the constraint equations are singular at the start";
    sys.displace(y, du.data(), 1.0);
  }
  sys.update_kinematics(t, y);
  cs->evaluate(sys.context(t));
  sys.get_velocities(y, u.data());
  cs->velocity_residual(u.data(), r.data());
  if (!cs->correction(r.data(), du.data())) return "the constraint equations are singular at the start";
  for (int i = 0; i < nu; ++i) u[i] += du[i];
  sys.set_velocities(y, u.data());
  return {};
}

// IDAS with its vectors, matrix and linear solver; frees them on destruction.
struct IdasRun {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector yy = nullptr, yp = nullptr, id = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  std::unique_ptr<GglResidual> res;
  UserData user{};
  int redundant = 0;  // constraint rows found redundant at the start
  std::string error;
  ~IdasRun() {
    if (mem) IDAFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    for (N_Vector v : {yy, yp, id})
      if (v) N_VDestroy(v);
    if (ctx) SUNContext_Free(&ctx);
  }
  bool check(int flag, const char* what) {
    if (flag >= 0) return true;
    error = std::string("IDAS ") + what + " failed (" + IDAGetReturnFlagName(flag) + ")";
    return false;
  }
};

// Sets up IDAS from y at t0 and makes the start consistent (see the top).
bool start(IdasRun& run, System& sys, std::vector<double>& y, double t0, double t1, double rtol, double atol,
           double max_step) {
  if (sys.has_constraints()) {
    run.error = project_start(sys, t0, y.data());
    if (!run.error.empty()) return false;
  }
  run.res = std::make_unique<GglResidual>(sys);
  GglResidual& P = *run.res;
  run.redundant = P.find_redundant_rows(t0, y.data());
  const int ns = sys.size(), m = P.rows(), n = P.size();
  SUNContext_Create(nullptr, &run.ctx);
  run.yy = N_VNew_Serial(n, run.ctx), run.yp = N_VNew_Serial(n, run.ctx);
  double* Y = NV_DATA_S(run.yy);
  double* Yp = NV_DATA_S(run.yp);
  std::fill(Y, Y + n, 0.0);
  std::fill(Yp, Yp + n, 0.0);
  std::copy(y.begin(), y.end(), Y);
  if (m == 0) {
    sys.rhs(t0, y.data(), Yp);  // an ODE: y'(t0) = f(t0, y0) is consistent
  } else {
    // Guesses for IDACalcIC: q' = T(q) u, u' = 0, lambda = mu = 0.
    sys.rhs(t0, y.data(), Yp);
    for (const auto& b : sys.model().bodies) {
      if (!b.dynamic()) continue;
      const int vo = b.kind == BodyKind::Rigid ? rl::v : pl::v, nv = b.kind == BodyKind::Rigid ? 6 : 3;
      std::fill(Yp + b.state_offset + vo, Yp + b.state_offset + vo + nv, 0.0);
    }
  }
  run.mem = IDACreate(run.ctx);
  run.A = SUNSparseMatrix(n, n, P.nonzeros(), CSC_MAT, run.ctx);
  P.copy_pattern(run.A);
  run.LS = SUNLinSol_KLU(run.yy, run.A, run.ctx);
  run.user = {&P, &sys, run.mem, ns, rtol, atol, false, nullptr, 0};
  if (!run.check(IDAInit(run.mem, residual_cb, t0, run.yy, run.yp), "IDAInit") ||
      !run.check(m > 0 ? IDAWFtolerances(run.mem, weights_cb) : IDASStolerances(run.mem, rtol, atol), "tolerances") ||
      !run.check(IDASetUserData(run.mem, &run.user), "user data") ||
      !run.check(IDASetLinearSolver(run.mem, run.LS, run.A), "KLU") ||
      !run.check(IDASetJacFn(run.mem, jacobian_cb), "Jacobian") ||
      (max_step > 0 && !run.check(IDASetMaxStep(run.mem, max_step), "max step")) ||
      !run.check(IDASetMaxNumSteps(run.mem, 1000000), "max steps") ||
      (sys.switch_count() > 0 && !run.check(IDARootInit(run.mem, sys.switch_count(), roots_cb), "root finding")))
    return false;
  if (m > 0) {
    run.id = N_VNew_Serial(n, run.ctx);
    double* id = NV_DATA_S(run.id);
    std::fill(id, id + ns, 1.0);      // q, u differential
    std::fill(id + ns, id + n, 0.0);  // lambda, mu algebraic
    if (!run.check(IDASetId(run.mem, run.id), "IDASetId") ||
        !run.check(IDASetSuppressAlg(run.mem, SUNTRUE), "IDASetSuppressAlg"))
      return false;
    P.set_ic_mode(true);
    run.user.ic = true;
    const int flag = IDACalcIC(run.mem, IDA_YA_YDP_INIT, t1);
    P.set_ic_mode(false);
    run.user.ic = false;
    if (flag < 0) {
      run.error = std::string("IDACalcIC found no consistent start (") + IDAGetReturnFlagName(flag) + ")";
      return false;
    }
    if (!run.check(IDAGetConsistentIC(run.mem, run.yy, run.yp), "IDAGetConsistentIC") ||
        !run.check(IDAReInit(run.mem, t0, run.yy, run.yp), "IDAReInit"))
      return false;
    std::copy(Y, Y + ns, y.begin());
  }
  return true;
}

class Idas : public Integrator {
 public:
  Idas(double rtol, double atol, double max_step) : rtol_(rtol), atol_(atol), max_step_(max_step) {}

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end, double dt_out,
                              OutputSink& sink, SolverStats& stats) override {
    const auto times = output_times(t0, t_end, dt_out);
    auto run = std::make_unique<IdasRun>();
    if (!begin(*run, sys, y, t0, times.size() > 1 ? times[1] : t_end, t_end)) {
      if (ConstraintSolver* cs = sys.constraint_solver()) cs->unlatch();
      return {false, t0, "at t = " + std::to_string(t0) + " s: " + run->error};
    }
    const int ns = sys.size(), nsw = sys.switch_count(), first_constraint_switch = sys.force_switch_count();
    std::vector<int> roots(std::max(nsw, 1));
    // Hysteresis of the element switches: after a root of g_k going up
    // (down), IDAS sees g_k + band (g_k - band), so that the next root is
    // where g_k has come back down to -band (up to +band). A switch held on
    // its threshold by a joint or a contact at rest (a shock absorber at
    // zero stroke, locked) moves by round-off and by the Newton tolerance
    // about it; without a band each of its sign changes stopped the
    // integrator (27 000 stops in 0.03 s). The band, 10 (atol + rtol L), L
    // the model's size, is well above that noise and well below any motion
    // the tolerances resolve; only where the integrator restarts moves (a
    // return through the threshold is stopped at band beyond it), not the
    // forces, which switch at g = 0 as before.
    std::vector<double> shift(std::max(first_constraint_switch, 1), 0.0);
    const double band = 10 * (atol_ + rtol_ * sys.position_scale(y.data()));
    auto hook = [&](IdasRun& r) { r.user.shift = shift.data(), r.user.nshift = first_constraint_switch; };
    hook(*run);
    IntegrationResult result{true, t_end, {}};
    sink.sample(t0, y.data());
    RunTotals done;
    // Joint closure at the output samples, and the rows taken out as redundant (per joint, largest over the runs).
    const bool measure = sys.has_constraints();
    auto closure = [&](double t) {
      if (!measure) return;
      const auto [phi, rate] = sys.constraint_residual(t, y.data());
      stats.constraint_drift = std::max(stats.constraint_drift, phi);
      stats.velocity_drift = std::max(stats.velocity_drift, rate);
    };
    auto note_redundant = [&](const IdasRun& r) {
      if (!r.res) return;
      for (const auto& [joint, n] : r.res->redundant_joints()) {
        const std::string name = joint;  // (a structured binding is not captured by lambdas before C++20)
        auto it = std::find_if(stats.redundant_rows.begin(), stats.redundant_rows.end(),
                               [&](const auto& e) { return e.first == name; });
        if (it == stats.redundant_rows.end()) stats.redundant_rows.emplace_back(name, n);
        else it->second = std::max(it->second, n);
      }
    };
    if (measure) stats.constraint_drift = stats.velocity_drift = 0;
    closure(t0);
    note_redundant(*run);
    for (std::size_t j = 1; j < times.size(); ++j) {
      double tret = times[j - 1];
      int flag = IDASolve(run->mem, times[j], &tret, run->yy, run->yp, IDA_NORMAL);
      // A switch (rope slack, contact made, gap closed): the step ended on the
      // kink; carry on from there to the output time.
      while (flag == IDA_ROOT_RETURN) {
        ++stats.switch_events;
        done.add(*run);
        IDAGetRootInfo(run->mem, roots.data());
        for (int k = 0; k < first_constraint_switch; ++k)
          if (roots[k] != 0) shift[k] = roots[k] > 0 ? band : -band;
        bool rows_switch = false;
        for (int k = first_constraint_switch; k < nsw; ++k) rows_switch |= roots[k] != 0;
        if (rows_switch) {
          // A guide let an element go: constraint rows are off from here, so
          // lambda, mu and u' jump. Start again, consistently, just past the
          // root (where the rows are off for certain).
          std::copy(NV_DATA_S(run->yy), NV_DATA_S(run->yy) + ns, y.begin());
          const double t_restart = std::min(times[j], tret + 1e-9 * std::max(1.0, std::abs(tret)));
          run = std::make_unique<IdasRun>();
          done.new_run();
          // IDACalcIC wants its first output time well clear of the start.
          if (!begin(*run, sys, y, t_restart, t_restart + (times[j] - times[j - 1]), t_end)) {
            if (ConstraintSolver* cs = sys.constraint_solver()) cs->unlatch();
            stats.steps = done.steps, stats.rejected_steps = done.fails;  // what was done before
            stats.jacobians = done.jacobians, stats.rhs_evaluations = done.evaluations;
            return {false, t_restart, "at t = " + std::to_string(t_restart) + " s: " + run->error};
          }
          hook(*run);
          note_redundant(*run);
          tret = t_restart;
        } else {
          // A switch function like l - L of a 1 km rope is quantised near its root
          // (rounding of two 1000 m lengths), so IDAS may find it "zero at and
          // near" the root and refuse to go on. Restarting the integration at the
          // switch (it is a kink anyway: BDF history across it is of little use)
          // masks a function that is zero at the start instead. The forces are
          // continuous at a kink, so (y, y') stays consistent.
          IDAReInit(run->mem, tret, run->yy, run->yp);
          done.restart_counts(*run);
        }
        IDASetNoInactiveRootWarn(run->mem);
        flag = tret < times[j] ? IDASolve(run->mem, times[j], &tret, run->yy, run->yp, IDA_NORMAL) : IDA_SUCCESS;
      }
      if (flag < 0) {
        std::ostringstream msg;
        msg << "IDAS failed at t = " << tret << " s: " << IDAGetReturnFlagName(flag);
        result = {false, tret, msg.str()};
        break;
      }
      std::copy(NV_DATA_S(run->yy), NV_DATA_S(run->yy) + ns, y.begin());
      const std::string bad = sys.check(y.data());
      if (!bad.empty()) {
        // An element's fault (a rope at its floor) stops the run; the rest is a divergence.
        result = {false, tret, std::string(sys.fault().empty() ? "diverged" : "stopped") + " at t = " +
                                   std::to_string(tret) + " s: " + bad};
        break;
      }
      // History variables move on at the output times (IDA_NORMAL steps
      // internally between them): an element with history whose law needs
      // every internal step committed wants rk4, dopri5 or generalized_alpha.
      sys.commit(times[j], y.data());
      sink.sample(times[j], y.data());
      closure(times[j]);
    }
    done.add(*run);
    if (ConstraintSolver* cs = sys.constraint_solver()) cs->unlatch();
    stats.steps = done.steps;
    stats.rejected_steps = done.fails;
    stats.jacobians = done.jacobians;
    stats.rhs_evaluations = done.evaluations;
    return result;
  }

  std::string describe() const override {
    std::ostringstream s;
    s << "idas rtol=" << rtol_ << " atol=" << atol_;
    if (max_step_ > 0) s << " max_step=" << max_step_;
    return s.str();
  }

 private:
  // Step, failure, matrix and evaluation counts over the IDAS runs of one
  // stage (one more after each restart at a constraint switch).
  struct RunTotals {
    long steps = 0, fails = 0, jacobians = 0, evaluations = 0;
    long seen_steps = 0, seen_fails = 0;  // of the current run, already added
    void add(IdasRun& run) {
      long s = 0, e = 0;
      IDAGetNumSteps(run.mem, &s);
      IDAGetNumErrTestFails(run.mem, &e);
      steps += s - seen_steps, fails += e - seen_fails;
      seen_steps = s, seen_fails = e;
      jacobians += run.res->jacobians() - seen_jac, evaluations += run.res->evaluations() - seen_eval;
      seen_jac = run.res->jacobians(), seen_eval = run.res->evaluations();
    }
    // IDAReInit sets IDAS's counters to zero; a new run starts them at zero too.
    void restart_counts(IdasRun&) { seen_steps = seen_fails = 0; }
    void new_run() { seen_steps = seen_fails = 0, seen_jac = seen_eval = 0; }
    long seen_jac = 0, seen_eval = 0;
  };

  // A run of IDAS from (t0, y); the constraints' own switches are latched at
  // t0 for the run (integrate() starts a new run at each of them).
  bool begin(IdasRun& run, System& sys, std::vector<double>& y, double t0, double t1, double t_end) {
    if (ConstraintSolver* cs = sys.constraint_solver()) {
      cs->unlatch();
      sys.update_kinematics(t0, y.data());
      cs->latch(sys.context(t0));
    }
    return start(run, sys, y, t0, t1, rtol_, atol_, max_step_) && run.check(IDASetStopTime(run.mem, t_end), "stop time");
  }

  double rtol_, atol_, max_step_;
};

}  // namespace

IdasStart idas_consistent_start(System& sys, std::vector<double>& y, double t0, double t1, double rtol,
                                double atol) {
  IdasRun run;
  IdasStart out;
  out.ok = start(run, sys, y, t0, t1, rtol, atol, 0.0);
  out.message = run.error;
  if (run.res) {
    out.multipliers = run.res->rows();
    out.jacobian_groups = run.res->groups();
    out.jacobian_nonzeros = run.res->nonzeros();
    out.redundant_rows = run.redundant;
  }
  if (run.yy) {
    const int n = int(NV_LENGTH_S(run.yy));
    out.Y.assign(NV_DATA_S(run.yy), NV_DATA_S(run.yy) + n);
    out.Yp.assign(NV_DATA_S(run.yp), NV_DATA_S(run.yp) + n);
  }
  return out;
}

void register_idas(Registry& reg) {
  TypeInfo t;
  t.name = "idas";
  t.category = Category::Solver;
  t.summary = "SUNDIALS IDAS: variable-order BDF on the stabilised index-2 (GGL) form, consistent start by "
              "IDACalcIC, KLU sparse direct solver with a coloured-FD iteration matrix, root finding at switches";
  t.params = {param("rtol", PType::Number, "relative tolerance").gt(0).def(1e-6),
              param("atol", PType::Number, "absolute tolerance").gt(0).def(1e-8),
              param("max_step", PType::Number, "largest step; 0 = no limit").u("s").ge(0).def(0.0),
              // Older scenes set it for the index-1 form's drift projection;
              // the GGL form holds the constraints itself, so it is accepted
              // and not used (documented as such, not an unknown key).
              param("drift_limit", PType::Number, "not used since idas holds the constraints in the GGL form "
                    "(accepted for scenes written for the earlier index-1 form)").u("m").gt(0)};
  t.make_solver = [](const ParamReader& r) {
    return std::make_shared<Idas>(r.number("rtol"), r.number("atol"), r.number("max_step"));
  };
  reg.add(std::move(t));
}

}  // namespace offdyn
