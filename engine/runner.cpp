#include "engine/runner.hpp"

#include "engine/ranges.hpp"
#include "engine/stages.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "engine/column_stats.hpp"
#include "engine/integrator.hpp"
#include "engine/stability.hpp"
#include "engine/system.hpp"

namespace offdyn {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A bar on a terminal, a line per 10 % otherwise; silent for the first 2 s.
class Progress {
 public:
  Progress(bool quiet, double t0, double t1) : quiet_(quiet), t0_(t0), t1_(t1), tty_(isatty(2)) {}
  void update(double t) {
    if (quiet_ || t1_ <= t0_) return;
    const double wall = seconds_since(start_);
    if (wall < 2.0) return;
    const double f = std::clamp((t - t0_) / (t1_ - t0_), 0.0, 1.0);
    if (tty_) {
      if (wall - last_ < 0.2 && f < 1) return;
      last_ = wall;
      const int n = int(f * 40);
      std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.3f s  wall %.1f s", std::string(n, '#').c_str(),
                   std::string(40 - n, ' ').c_str(), 100 * f, t, wall);
      drawn_ = true;
    } else {
      const int decile = int(f * 10 + 1e-9);
      if (decile <= last_decile_) return;
      last_decile_ = decile;
      std::fprintf(stderr, "progress %3d%%  t = %.3f s  wall %.1f s\n", decile * 10, t, wall);
    }
  }
  void done() {
    if (drawn_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_;
  double t0_, t1_;
  bool tty_;
  Clock::time_point start_ = Clock::now();
  double last_ = -1;
  int last_decile_ = 0;
  bool drawn_ = false;
};

class ResultWriter : public OutputSink {
 public:
  ResultWriter(System& sys, const std::filesystem::path& dir, Progress& progress, RangeRecorder& ranges,
               RowObserver* observer)
      : sys_(sys), progress_(progress), ranges_(ranges), observer_(observer) {
    const Model& m = sys.model();
    // Columns in the order the user listed them (a channel or one column of it).
    std::vector<std::pair<const Channel*, int>> picks;  // column -1: all of them
    if (m.output_channels.empty())
      for (const auto& c : m.channels) picks.push_back({&c, -1});
    for (const auto& w : m.output_channels)
      for (const auto& c : m.channels) {
        if (c.name == w) picks.push_back({&c, -1});
        const auto cols = column_names(c);
        for (std::size_t j = 0; j < cols.size(); ++j)
          if (cols[j] == w && c.size > 1) picks.push_back({&c, int(j)});
      }
    std::map<const Channel*, int> offset;  // of each sampled channel in row_
    for (const auto& [c, col] : picks)
      if (!offset.count(c)) offset[c] = int(all_columns_), channels_.push_back(c), all_columns_ += c->size;
    for (const auto& [c, col] : picks) {
      const auto cols = column_names(*c);
      for (int j = 0; j < c->size; ++j)
        if (col < 0 || col == j) keep_.push_back(offset[c] + j), names_.push_back(cols[j]);
    }
    row_.assign(all_columns_, 0.0);
    kept_.assign(keep_.size(), 0.0);
    if (observer_) observer_->columns(names_);
    stats_.resize(names_.size());
    csv_.open(dir / "timeseries.csv");
    csv_ << "time";
    for (const auto& n : names_) csv_ << ',' << n;
    csv_ << '\n';
    csv_ << std::setprecision(12);
    last_flush_ = Clock::now();
  }

  void sample(double t, const double* y) override {
    sys_.sample(t, y, channels_, row_.data());
    if (!ranges_.empty()) ranges_.observe(t, sys_.workspace().outputs.data(), sys_.model().output_dt);
    csv_ << t;
    for (std::size_t j = 0; j < keep_.size(); ++j) {
      const double v = row_[keep_[j]];
      csv_ << ',' << v;
      stats_[j].add(v);
      kept_[j] = v;
    }
    csv_ << '\n';
    if (observer_) observer_->row(t, kept_.data());
    ++rows_;
    // Streamed: a crash or a killed run still leaves what was computed.
    if (seconds_since(last_flush_) > 0.5) csv_.flush(), last_flush_ = Clock::now();
    progress_.update(t);
  }

  void close() { csv_.flush(); }
  bool good() const { return csv_.good(); }
  long rows() const { return rows_; }

  // Columns that held a non-finite sample (their summary statistics are NaN).
  std::vector<std::string> non_finite_columns() const {
    std::vector<std::string> out;
    for (std::size_t j = 0; j < names_.size(); ++j)
      if (stats_[j].non_finite > 0) out.push_back(names_[j]);
    return out;
  }

  nlohmann::json channel_summary() const {
    nlohmann::json out = nlohmann::json::object();
    for (std::size_t j = 0; j < names_.size(); ++j) {
      if (stats_[j].n > 0) out[names_[j]] = stats_[j].to_json();
    }
    return out;
  }

 private:
  System& sys_;
  Progress& progress_;
  RangeRecorder& ranges_;
  RowObserver* observer_;
  std::vector<double> kept_;  // the row as written, for the observer
  std::vector<const Channel*> channels_;
  std::vector<int> keep_;
  std::vector<std::string> names_;
  std::size_t all_columns_ = 0;
  std::vector<double> row_;
  std::vector<ColumnStats> stats_;
  std::ofstream csv_;
  Clock::time_point last_flush_;
  long rows_ = 0;
};

// static.json: every column of every channel at the equilibrium.
void write_static(System& sys, double t, const std::vector<double>& y, const std::filesystem::path& dir) {
  const Model& m = sys.model();
  std::vector<const Channel*> all;
  int width = 0;
  for (const auto& c : m.channels) all.push_back(&c), width += c.size;
  std::vector<double> row(width);
  sys.sample(t, y.data(), all, row.data());
  nlohmann::json out = nlohmann::json::object();
  int col = 0;
  for (const Channel* c : all)
    for (const auto& name : column_names(*c)) out[name] = row[col++];
  std::ofstream(dir / "static.json") << out.dump(2) << '\n';
}

// Refuses a fixed step above the stability limit of the stiffest element.
bool step_is_stable(const Model& model, bool force, std::ostream& log) {
  const auto limits = stability_limits(model);
  if (limits.empty()) return true;
  const StabilityLimit& worst = limits.front();
  bool ok = true;
  for (const auto& st : model.stages) {
    if (!st.solver) continue;
    const double dt = st.solver->fixed_step(), bound = st.solver->stability_bound();
    if (!(dt > 0 && bound > 0) || worst.lambda * dt <= bound) continue;
    const double limit = bound / worst.lambda;
    char msg[1024];
    std::snprintf(msg, sizeof msg,
                 "offdyn: %s: %s: dt = %g s is above the stability limit %.3g s set by element '%s' "
                 "(k = %.3g, mass or inertia %.3g, |lambda| = %.3g 1/s). Use dt <= %.2g s, an adaptive solver "
                 "(dopri5), or --force to run anyway.\n",
                 force ? "warning" : "error", st.pointer.c_str(), dt, limit, worst.element.c_str(), worst.k,
                 worst.mass, worst.lambda, 0.5 * limit);
    log << msg;
    ok = false;
  }
  return ok || force;
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case 0: return "stop requested";
    default: return "signal " + std::to_string(sig);
  }
}

}  // namespace

int run_model(const Model& model, const RunOptions& opt) {
  std::ostream& log = opt.log ? *opt.log : std::cerr;
  if (!step_is_stable(model, opt.force, log)) return 2;
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) {
    log << "offdyn: cannot create output folder '" << opt.out_dir.string()
              << "': " << ec.message() << '\n';
    return 2;
  }
  System sys(model);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  const double t_last = model.stages.empty() ? 0 : [&] {
    double s = 0;
    for (const auto& st : model.stages) s += st.t_end;
    return s;
  }();
  Progress progress(opt.quiet, 0, t_last);
  RangeRecorder ranges(model);
  ResultWriter writer(sys, opt.out_dir, progress, ranges, opt.observer);
  if (!writer.good()) {
    log << "offdyn: cannot write to '" << opt.out_dir.string() << "'\n";
    return 2;
  }
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& n : model.notes) log << "offdyn: " << n << '\n';
  int code = 0;
  std::string failure;
  double interrupted_at = 0;
  const auto wall0 = Clock::now();
  run_stages(model, sys, y, t, writer, [&](const Stage& st, const StageOutcome& o) {
    if (o.interrupted) {
      code = kExitInterrupted, failure = o.message, interrupted_at = o.t_end;
    } else if (!o.ok) {
      failure = st.kind == Stage::Kind::Static && o.ran ? "static stage " + st.pointer + ": " + o.message : o.message;
      code = 3;
    }
    if (!o.ran) return;
    for (const auto& w : o.warnings) log << "offdyn: warning: " << st.pointer << ": " << w << '\n';
    if (st.kind == Stage::Kind::Static) {
      const StaticResult& r = o.statics;
      for (const auto& n : r.notes) log << "offdyn: " << st.pointer << ": " << n << '\n';
      stages.push_back({{"type", "static"},
                        {"solver", st.static_solver->describe()},
                        {"t", o.t_end},
                        {"iterations", r.iterations},
                        {"load_steps", r.load_steps},
                        {"force_residual", r.force_residual},
                        {"constraint_residual", r.constraint_residual},
                        {"force_scale", r.force_scale},
                        {"force_tolerance", r.force_tolerance},
                        {"at_round_off_floor", r.at_round_off_floor},
                        {"negative_stiffness_directions", r.negative_stiffness_directions},
                        {"stable", r.negative_stiffness_directions == 0},
                        {"stability_restarts", r.stability_restarts},
                        {"notes", r.notes},
                        {"warnings", r.warnings},
                        {"dynamic_relaxation", r.relaxed},
                        {"jacobians", r.jacobians},
                        {"jacobian_evaluations", r.jacobian_evaluations},
                        {"jacobian_fallbacks", r.jacobian_fallbacks},
                        {"wall_seconds", o.wall_seconds},
                        {"ok", r.ok}});
      write_static(sys, o.t_end, y, opt.out_dir);  // leaves the outputs of the equilibrium in the workspace
      if (!ranges.empty()) ranges.snapshot("static", o.t_end, sys.workspace().outputs.data());
      return;
    }
    const SolverStats& stats = o.stats;
    stages.push_back({{"type", "dynamic"},
                      {"solver", st.solver->describe()},
                      {"t_start", o.t_start},
                      {"t_end", o.t_end},
                      {"steps", stats.steps},
                      {"rhs_evaluations", stats.rhs_evaluations},
                      {"rejected_steps", stats.rejected_steps},
                      {"jacobians", stats.jacobians},
                      {"jacobian_evaluations", stats.jacobian_evaluations},
                      {"switch_events", stats.switch_events},
                      {"warnings", o.warnings},
                      {"wall_seconds", stats.wall_seconds},
                      {"ok", o.ok}});
    nlohmann::json& dyn = stages.back();
    if (o.interrupted) dyn["interrupted"] = true;
    if (stats.constraint_drift >= 0) dyn["constraint_drift"] = stats.constraint_drift;
    if (stats.velocity_drift >= 0) dyn["velocity_drift"] = stats.velocity_drift;
    if (stats.constraint_drift >= 0 || !stats.redundant_rows.empty()) {  // idas checks for them always
      nlohmann::json joints = nlohmann::json::object();
      int rows = 0;
      for (const auto& [name, n] : stats.redundant_rows) joints[name] = n, rows += n;
      dyn["redundant_rows"] = rows;
      dyn["redundant_joints"] = joints;
    }
  }, opt.strict);
  const bool interrupted = code == kExitInterrupted;
  // Statics only: one row at the equilibrium (not where a stop left y: mid-step).
  if (writer.rows() == 0 && !interrupted) writer.sample(t, y.data());
  writer.close();
  if (!ranges.empty()) {
    if (!interrupted && (model.stages.empty() || model.stages.back().kind == Stage::Kind::Dynamic)) {
      sys.sample(t, y.data(), {}, nullptr);
      ranges.snapshot("end", t, sys.workspace().outputs.data());
    }
    ranges.write(opt.out_dir / "ranges.csv");
  }
  progress.done();
  nlohmann::json summary = {{"scene", opt.scene_file},
                            {"case", opt.case_name},
                            {"status", code == 0 ? "ok" : interrupted ? "interrupted" : "failed"},
                            {"notes", model.notes},
                            {"stages", stages},
                            {"rows", writer.rows()},
                            {"wall_seconds", seconds_since(wall0)},
                            {"channels", writer.channel_summary()}};
  nlohmann::json units = nlohmann::json::object();  // by channel: plots and reports label with them
  for (const auto& c : model.channels) units[c.name] = c.unit;
  summary["units"] = units;
  if (interrupted) {
    summary["interrupted_at"] = interrupted_at;  // simulated time of the last row written
    summary["signal"] = signal_name(stop_signal());
  } else if (code != 0) {
    summary["error"] = failure;
  }
  if (const auto bad = writer.non_finite_columns(); !bad.empty()) {
    log << "offdyn: warning: " << bad.size() << " column(s) hold non-finite samples (their min, max and mean "
              << "in summary.json are null), first '" << bad.front() << "'\n";
  }
  std::ofstream(opt.out_dir / "summary.json") << summary.dump(2) << '\n';
  if (interrupted) {
    log << "offdyn: " << failure << " (" << signal_name(stop_signal()) << "); results up to then are in "
              << opt.out_dir.string() << "/\n";
  } else if (code != 0) {
    log << "offdyn: analysis failed: " << failure << "\n"
              << "offdyn: results up to the failure are in " << opt.out_dir.string() << "/\n";
  } else if (!opt.quiet) {
    log << "offdyn: wrote " << writer.rows() << " rows to "
              << (opt.out_dir / "timeseries.csv").string() << " and summary.json\n";
  }
  return code;
}

}  // namespace offdyn
