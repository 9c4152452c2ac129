// `idas`: SUNDIALS IDAS (variable-order, variable-step BDF) on the residual
// F(t, y, y') = y' - f(t, y), with a sparse Jacobian dF/dy + cj dF/dy' =
// cj I - df/dy (df/dy by coloured finite differences) solved by KLU.
// Constraint form: index-1 ODE, the joints' multipliers from the Schur
// complement inside f, plus projection of q and u onto Phi = 0, Phi' = 0 at
// an output time where |Phi| exceeds drift_limit, followed by IDAReInit
// (documented in docs/scene-format.md). The initial y' = f(t0, y0) is consistent by
// construction, so IDACalcIC has nothing to correct for this form. Root
// finding on the elements' switch functions stops steps at every kink
// (rope slack/taut, contact made/lost, clearance closed/open).
#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "engine/integrator.hpp"
#include "engine/jacobian.hpp"
#include "engine/system.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {
namespace {

struct IdasData {
  System* sys;
  FdJacobian* jac;
  std::vector<double> f;
  long jacobians = 0;
};

int residual(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto* d = static_cast<IdasData*>(user);
  const int n = int(NV_LENGTH_S(yy));
  d->sys->rhs(t, NV_DATA_S(yy), d->f.data());
  const double* p = NV_DATA_S(yp);
  double* r = NV_DATA_S(rr);
  for (int i = 0; i < n; ++i) {
    r[i] = p[i] - d->f[i];
    if (!std::isfinite(r[i])) return 1;  // recoverable: IDAS retries with a smaller step
  }
  return 0;
}

int jacobian(sunrealtype t, sunrealtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix JJ, void* user, N_Vector,
             N_Vector, N_Vector) {
  auto* d = static_cast<IdasData*>(user);
  d->sys->rhs(t, NV_DATA_S(yy), d->f.data());
  d->jac->evaluate(t, NV_DATA_S(yy), d->f.data());
  ++d->jacobians;
  const Eigen::SparseMatrix<double>& J = d->jac->matrix();
  sunindextype* colptr = SUNSparseMatrix_IndexPointers(JJ);
  sunindextype* rowval = SUNSparseMatrix_IndexValues(JJ);
  double* val = SUNSparseMatrix_Data(JJ);
  const int n = int(J.cols());
  for (int c = 0; c <= n; ++c) colptr[c] = J.outerIndexPtr()[c];
  for (int c = 0; c < n; ++c)
    for (int k = J.outerIndexPtr()[c]; k < J.outerIndexPtr()[c + 1]; ++k) {
      rowval[k] = J.innerIndexPtr()[k];
      val[k] = -J.valuePtr()[k] + (J.innerIndexPtr()[k] == c ? cj : 0.0);
    }
  return 0;
}

int roots(sunrealtype t, N_Vector yy, N_Vector, sunrealtype* g, void* user) {
  static_cast<IdasData*>(user)->sys->switches(t, NV_DATA_S(yy), g);
  return 0;
}

class Idas : public Integrator {
 public:
  Idas(double rtol, double atol, double max_step, double drift)
      : rtol_(rtol), atol_(atol), max_step_(max_step), drift_limit_(drift) {}

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end, double dt_out,
                              OutputSink& sink, SolverStats& stats) override {
    const int n = int(y.size());
    SUNContext ctx = nullptr;
    SUNContext_Create(nullptr, &ctx);
    FdJacobian jac(sys);
    IdasData data{&sys, &jac, std::vector<double>(n), 0};
    N_Vector yy = N_VNew_Serial(n, ctx), yp = N_VNew_Serial(n, ctx);
    std::copy(y.begin(), y.end(), NV_DATA_S(yy));
    sys.rhs(t0, y.data(), NV_DATA_S(yp));  // consistent y'(t0)
    void* mem = IDACreate(ctx);
    SUNMatrix A = SUNSparseMatrix(n, n, jac.matrix().nonZeros(), CSC_MAT, ctx);
    SUNLinearSolver LS = SUNLinSol_KLU(yy, A, ctx);
    const long rhs0 = sys.rhs_count();
    IntegrationResult result{true, t_end, {}};
    auto cleanup = [&] {
      IDAFree(&mem);
      SUNLinSolFree(LS);
      SUNMatDestroy(A);
      N_VDestroy(yy);
      N_VDestroy(yp);
      SUNContext_Free(&ctx);
    };
    auto check = [&](int flag, const char* what) {
      if (flag >= 0) return true;
      result = {false, t0, std::string("IDAS ") + what + " failed (flag " + std::to_string(flag) + ")"};
      return false;
    };
    if (!check(IDAInit(mem, residual, t0, yy, yp), "IDAInit") || !check(IDASStolerances(mem, rtol_, atol_), "tolerances") ||
        !check(IDASetUserData(mem, &data), "user data") || !check(IDASetLinearSolver(mem, LS, A), "KLU") ||
        !check(IDASetJacFn(mem, jacobian), "Jacobian") || !check(IDASetStopTime(mem, t_end), "stop time") ||
        (max_step_ > 0 && !check(IDASetMaxStep(mem, max_step_), "max step")) ||
        !check(IDASetMaxNumSteps(mem, 1000000), "max steps") ||
        (sys.switch_count() > 0 && !check(IDARootInit(mem, sys.switch_count(), roots), "root finding"))) {
      cleanup();
      return result;
    }
    const auto times = output_times(t0, t_end, dt_out);
    sink.sample(t0, y.data());
    long steps_before = 0, fails_before = 0;
    for (std::size_t j = 1; j < times.size(); ++j) {
      double tret = times[j - 1];
      int flag = IDASolve(mem, times[j], &tret, yy, yp, IDA_NORMAL);
      // A switch (rope slack, contact made, gap closed): the step ended on the
      // kink; carry on from there to the output time.
      while (flag == IDA_ROOT_RETURN) {
        ++stats.switch_events;
        // A switch function like l - L of a 1 km rope is quantised near its root
        // (rounding of two 1000 m lengths), so IDAS may find it "zero at and
        // near" the root and refuse to go on. Restarting the integration at the
        // switch (it is a kink anyway: BDF history across it is of little use)
        // masks a function that is zero at the start instead.
        long s = 0, e = 0;
        IDAGetNumSteps(mem, &s);
        IDAGetNumErrTestFails(mem, &e);
        steps_before += s, fails_before += e;
        IDAReInit(mem, tret, yy, yp);
        IDASetNoInactiveRootWarn(mem);
        flag = IDASolve(mem, times[j], &tret, yy, yp, IDA_NORMAL);
      }
      if (flag < 0) {
        std::ostringstream m;
        m << "IDAS failed at t = " << tret << " s: " << IDAGetReturnFlagName(flag);
        result = {false, tret, m.str()};
        break;
      }
      std::copy(NV_DATA_S(yy), NV_DATA_S(yy) + n, y.begin());
      const std::string bad = sys.check(y.data());
      if (!bad.empty()) {
        result = {false, tret, "diverged at t = " + std::to_string(tret) + " s: " + bad};
        break;
      }
      // Remove the drift once it exceeds the tolerance, and restart BDF from the projected state.
      const auto drift = sys.has_constraints() ? sys.constraint_residual(times[j], y.data()) : std::pair{0.0, 0.0};
      if (drift.first > drift_limit_ || drift.second > drift_limit_) {
        long s = 0, e = 0;
        IDAGetNumSteps(mem, &s);
        IDAGetNumErrTestFails(mem, &e);
        steps_before += s, fails_before += e;
        sys.project(times[j], y.data());
        std::copy(y.begin(), y.end(), NV_DATA_S(yy));
        sys.rhs(times[j], y.data(), NV_DATA_S(yp));
        IDAReInit(mem, times[j], yy, yp);
      }
      sink.sample(times[j], y.data());
    }
    long steps = 0, fails = 0;
    IDAGetNumSteps(mem, &steps);
    IDAGetNumErrTestFails(mem, &fails);
    stats.steps = steps + steps_before;
    stats.rejected_steps = fails + fails_before;
    stats.jacobians = data.jacobians;
    stats.rhs_evaluations = sys.rhs_count() - rhs0;
    cleanup();
    return result;
  }

  std::string describe() const override {
    std::ostringstream s;
    s << "idas rtol=" << rtol_ << " atol=" << atol_;
    if (max_step_ > 0) s << " max_step=" << max_step_;
    return s.str();
  }

 private:
  double rtol_, atol_, max_step_, drift_limit_;
};

}  // namespace

void register_idas(Registry& reg) {
  TypeInfo t;
  t.name = "idas";
  t.category = Category::Solver;
  t.summary = "SUNDIALS IDAS: variable-order BDF with a KLU sparse direct solver and a coloured-FD Jacobian";
  t.params = {param("rtol", PType::Number, "relative tolerance").gt(0).def(1e-6),
              param("atol", PType::Number, "absolute tolerance").gt(0).def(1e-8),
              param("max_step", PType::Number, "largest step; 0 = no limit").u("s").ge(0).def(0.0),
              param("drift_limit", PType::Number, "|Phi| or |Phi'| at an output time above which q and u are "
                    "projected and IDAS restarted").u("m, rad, m/s, rad/s").gt(0).def(1e-9)};
  t.make_solver = [](const ParamReader& r) {
    return std::make_shared<Idas>(r.number("rtol"), r.number("atol"), r.number("max_step"), r.number("drift_limit"));
  };
  reg.add(std::move(t));
}

}  // namespace offdyn
