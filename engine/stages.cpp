#include "engine/stages.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <exception>
#include <utility>

namespace offdyn {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "request_stop must be async-signal-safe");

// Thrown by StopSink out of a solver's integrate (between two output
// samples, never from inside a right-hand side) and caught in run_stages.
struct Interrupted {
  double t;
};
struct WallLimit {  // the run's wall-clock limit reached (thrown as Interrupted is)
  double t;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Passes the samples on; after one is written, a pending stop request (or
// the wall-clock limit passed) ends the integration. Every solver is
// stopped this way, none has to know. With checkpoints on (a solver that
// writes them), the stop waits for the solver's checkpoint at the end of
// that step, which is written first: a stopped run can be resumed from
// where it stopped.
class StopSink : public OutputSink {
 public:
  StopSink(OutputSink& inner, double max_wall) : inner_(inner), max_wall_(max_wall) {}
  void sample(double t, const double* y) override {
    inner_.sample(t, y);
    last_t_ = t;
    const bool stop = stop_requested(), wall = !stop && past_limit();
    if (!stop && !wall) return;
    if (checkpoints_) {
      pending_ = stop ? 1 : 2;
      return;
    }
    if (stop) throw Interrupted{t};
    throw WallLimit{t};
  }
  bool past_limit() const { return max_wall_ > 0 && seconds_since(start_) > max_wall_; }
  double max_wall() const { return max_wall_; }

  // A dynamic stage begins: checkpoints into cp (null: none) of `point`.
  void begin_stage(System& sys, Checkpointer* cp, RunPoint& point, const std::vector<double>* resume) {
    sys_ = &sys, checkpoints_ = cp, point_ = &point, resume_ = resume, pending_ = 0;
    if (cp) next_ = (std::floor(point.t / cp->every() + 1e-9) + 1) * cp->every();
  }
  void end_stage() { checkpoints_ = nullptr, resume_ = nullptr; }
  bool checkpoint_due(double t) override {
    return checkpoints_ && (pending_ || t >= next_ - 1e-9 * std::max(1.0, std::abs(t)));
  }
  void checkpoint(double t, const std::vector<double>& y, const std::vector<double>& solver_state) override {
    if (!checkpoints_) return;
    point_->begun = true, point_->t = t, point_->y = y, point_->solver = solver_state;
    point_->history = sys_->history();
    checkpoints_->save(*point_);
    next_ = (std::floor(t / checkpoints_->every() + 1e-9) + 1) * checkpoints_->every();
    if (pending_ == 1) throw Interrupted{last_t_};
    if (pending_ == 2) throw WallLimit{last_t_};
  }
  const std::vector<double>* resume_state() override { return std::exchange(resume_, nullptr); }

 private:
  OutputSink& inner_;
  double max_wall_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  System* sys_ = nullptr;
  Checkpointer* checkpoints_ = nullptr;
  RunPoint* point_ = nullptr;
  const std::vector<double>* resume_ = nullptr;
  double next_ = 0, last_t_ = 0;
  int pending_ = 0;  // 1: a stop request, 2: the wall-clock limit, after the next checkpoint
};

std::string wall_limit_message(double limit, double t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "wall-clock limit of %g s (--max-wall) reached at t = %.9g s", limit, t);
  return buf;
}
// A dynamic stage after a static one: a kinematic body already moving at
// its start carries bodies that statics left at rest on it, so the first
// step begins with an impact (a deck in heave under a gantry's supports).
std::vector<std::string> moving_supports(const Model& model, System& sys, double t, const std::vector<double>& y) {
  std::vector<std::string> out;
  sys.update_kinematics(t, y.data());
  const auto& kin = sys.workspace().kin;
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    if (model.bodies[b].dynamic()) continue;
    const double v = kin[b].v.norm(), w = kin[b].w.norm();
    if (v <= 1e-9 && w <= 1e-9) continue;
    for (const auto& f : model.forces) {
      const std::vector<int> bs = f->bodies();
      if (std::find(bs.begin(), bs.end(), int(b)) == bs.end()) continue;
      const auto dyn = std::find_if(bs.begin(), bs.end(), [&](int i) { return model.bodies[i].dynamic(); });
      if (dyn == bs.end()) continue;
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "kinematic body '%s' moves at the start (t = %g s: %.3g m/s, %.3g rad/s) while the static stage "
                    "left '%s' at rest on it through '%s': the first step starts with an impact (ramp the motion in)",
                    model.bodies[b].name.c_str(), t, v, w, model.bodies[*dyn].name.c_str(), f->name.c_str());
      out.push_back(buf);
      break;  // one element per kinematic body is enough to say it
    }
  }
  return out;
}

}  // namespace

void request_stop(int signal_number) noexcept {
  g_signal.store(signal_number, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_release);
}
bool stop_requested() noexcept { return g_stop.load(std::memory_order_acquire); }
int stop_signal() noexcept { return g_signal.load(std::memory_order_relaxed); }
void clear_stop() noexcept {
  g_stop.store(false, std::memory_order_release);
  g_signal.store(0, std::memory_order_relaxed);
}

std::string run_stages(const Model& model, System& sys, std::vector<double>& y, double& t, OutputSink& sink,
                       const StageDone& done, bool strict, double max_wall, Checkpointer* checkpoints,
                       const RunPoint* resume) {
  bool after_static = false;
  StopSink stop_sink(sink, max_wall);
  RunPoint point;  // where the run stands, for the checkpoints
  if (resume) {
    // Where the stages before began, and the current one when begun: their
    // joints are switched again from there, as they were the first time.
    const std::size_t n = std::min(resume->stage_starts.size(), std::size_t(resume->stage) + resume->begun);
    point.stage_starts.assign(resume->stage_starts.begin(), resume->stage_starts.begin() + n);
    for (std::size_t j = 0; j < n; ++j)
      if (std::string e = sys.begin_stage(model.stages[j], point.stage_starts[j].t, point.stage_starts[j].y.data());
          !e.empty())
        return "cannot resume: stage " + model.stages[j].pointer + " does not begin as before: " + e;
    sys.set_history(resume->history);
    after_static = resume->stage > 0 && model.stages[resume->stage - 1].kind == Stage::Kind::Static;
  }
  for (std::size_t k = resume ? std::size_t(resume->stage) : 0; k < model.stages.size(); ++k) {
    const Stage& st = model.stages[k];
    const bool mid = resume && k == std::size_t(resume->stage) && resume->begun;  // resumed inside this stage
    StageOutcome out;
    out.t_start = out.t_end = t;
    if (stop_requested()) {
      out.ok = false, out.interrupted = true;
      out.message = "interrupted before stage " + st.pointer;
      if (done) done(st, out);
      return out.message;
    }
    if (stop_sink.past_limit()) {
      out.ok = false, out.wall_limit = true;
      out.message = wall_limit_message(max_wall, t) + " before stage " + st.pointer;
      if (done) done(st, out);
      return out.message;
    }
    const double t_stage = mid ? point.stage_starts[k].t : t;  // where the stage began
    if (!mid) {
      point.stage_starts.push_back({t, y});
      if (std::string e = sys.begin_stage(st, t, y.data()); !e.empty()) {
        out.ok = false, out.message = e;
        if (done) done(st, out);
        return e;
      }
    }
    out.ran = true;
    out.t_start = t_stage;
    const auto t0 = std::chrono::steady_clock::now();
    if (st.kind == Stage::Kind::Dynamic && st.t_end <= 0) continue;
    const bool check_supports = st.kind == Stage::Kind::Dynamic && after_static && !mid;
    after_static = st.kind == Stage::Kind::Static;
    // An element or plugin that throws (a Jacobian block outside its
    // coupled_bodies, say) fails the stage like a solver failure: exit 3
    // with the results so far, not a lost run.
    try {
      if (check_supports) out.warnings = moving_supports(model, sys, t, y);
      if (strict && !out.warnings.empty()) {
        // Known before the stage integrates: fail at its start.
      } else if (st.kind == Stage::Kind::Static) {
        out.statics = st.static_solver->solve(sys, y, t);  // moves t to the stage's time
        out.ok = out.statics.ok, out.message = out.statics.message;
        out.t_end = t;
        out.warnings = out.statics.warnings;
        // An element outside its law at the equilibrium (a rope at its floor) fails it too.
        if (std::string f = out.ok ? sys.fault() : std::string(); !f.empty()) out.ok = false, out.message = f;
        // What elements say about the end of the stage (a contact sliding in statics).
        for (const std::string& n : sys.static_notes(t, y.data())) {
          if (out.ok) out.statics.notes.push_back(n);
          else out.message += "; " + n;
        }
      } else {
        point.stage = int(k), point.t = t;
        stop_sink.begin_stage(sys, checkpoints && st.solver->checkpoints() ? checkpoints : nullptr, point,
                              mid ? &resume->solver : nullptr);
        const IntegrationResult r =
            st.solver->integrate(sys, y, t_stage, t_stage + st.t_end, model.output_dt, stop_sink, out.stats);
        stop_sink.end_stage();
        out.ok = r.ok, out.message = r.message;
        out.t_end = r.ok ? t_stage + st.t_end : r.t_stop;
        if (r.ok) t = t_stage + st.t_end;
      }
    } catch (const WallLimit& w) {
      stop_sink.end_stage();
      out.ok = false, out.wall_limit = true;
      out.t_end = w.t;
      out.message = wall_limit_message(max_wall, w.t);
    } catch (const Interrupted& i) {
      stop_sink.end_stage();
      out.ok = false, out.interrupted = true;
      out.t_end = i.t;
      char buf[64];
      std::snprintf(buf, sizeof buf, "interrupted at t = %.9g s", i.t);
      out.message = buf;
    } catch (const std::exception& e) {
      stop_sink.end_stage();
      out.ok = false;
      out.message = std::string("internal error in stage ") + st.pointer + ": " + e.what();
    }
    out.wall_seconds = out.stats.wall_seconds = seconds_since(t0);
    // What elements have found doubtful over the stage (a surrogate outside its training range), once per run.
    if (!out.interrupted && !out.wall_limit)
      for (std::string& w : sys.new_warnings(out.ok ? t : out.t_end, y.data())) out.warnings.push_back(std::move(w));
    if (strict && out.ok && !out.warnings.empty()) {
      out.ok = false;
      out.message = "stage " + st.pointer + " ended with a warning (--strict): " + out.warnings.front();
    }
    if (done) done(st, out);
    if (!out.ok) return out.message.empty() ? "stage " + st.pointer + " failed" : out.message;
    if (checkpoints && k + 1 < model.stages.size()) {  // between stages: the next begins from here
      point.stage = int(k) + 1, point.begun = false, point.t = t, point.y = y;
      point.history = sys.history(), point.solver.clear();
      checkpoints->save(point);
    }
  }
  return {};
}

}  // namespace offdyn
