#include "engine/runner.hpp"

#include "engine/ranges.hpp"
#include "engine/stages.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "engine/checkpoint.hpp"
#include "engine/column_stats.hpp"
#include "engine/events.hpp"
#include "engine/hdf5_results.hpp"
#include "engine/vtk_series.hpp"
#include "engine/integrator.hpp"
#include "engine/planar.hpp"
#include "engine/redundant_rows.hpp"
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
  // resume_bytes >= 0: a resumed run, whose timeseries.csv is cut back to
  // that many bytes (the rows up to its checkpoint) and continued.
  ResultWriter(System& sys, const std::filesystem::path& dir, Progress& progress, RangeRecorder& ranges,
               bool csv = true, RowObserver* observer = nullptr, long long resume_bytes = -1)
      : sys_(sys), progress_(progress), ranges_(ranges), csv_on_(csv), observer_(observer), events_(sys.model()) {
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
    for (const Channel* c : events_.channels())  // output.events: sampled whether written or not
      if (!offset.count(c)) offset[c] = int(all_columns_), channels_.push_back(c), all_columns_ += c->size;
    events_.bind([&](const Channel* c) { return offset[c]; });
    for (const auto& [c, col] : picks) {
      const auto cols = column_names(*c);
      for (int j = 0; j < c->size; ++j)
        if (col < 0 || col == j) keep_.push_back(offset[c] + j), names_.push_back(cols[j]), units_.push_back(c->unit);
    }
    row_.assign(all_columns_, 0.0);
    kept_.assign(keep_.size(), 0.0);
    if (observer_) observer_->columns(names_);
    stats_.resize(names_.size());
    static_.assign(names_.size(), std::numeric_limits<double>::quiet_NaN());
    irregular_ = m.environment->wave_components().size() > 1;
    last_flush_ = Clock::now();
    if (!csv_on_) return;
    if (resume_bytes >= 0) {
      std::error_code ec;
      std::filesystem::resize_file(dir / "timeseries.csv", std::uintmax_t(resume_bytes), ec);
      if (!ec) csv_.open(dir / "timeseries.csv", std::ios::app);
      csv_ << std::setprecision(12);
      return;
    }
    csv_.open(dir / "timeseries.csv");
    csv_ << "time";
    for (const auto& n : names_) csv_ << ',' << n;
    csv_ << '\n';
    csv_ << std::setprecision(12);
  }

  void sample(double t, const double* y) override {
    sys_.sample(t, y, channels_, row_.data());
    events_.observe(t, row_.data());
    if (!ranges_.empty()) ranges_.observe(t, sys_.workspace().outputs.data(), sys_.model().output_dt);
    if (vtk_) vtk_->sample(t, sys_);
    for (std::size_t j = 0; j < keep_.size(); ++j) {
      kept_[j] = row_[keep_[j]];
      stats_[j].add(t, kept_[j]);
    }
    if (h5_) h5_->row(t, kept_.data());
    if (csv_on_) {
      csv_ << t;
      for (double v : kept_) csv_ << ',' << v;
      csv_ << '\n';
      // Streamed: a crash or a killed run still leaves what was computed.
      if (seconds_since(last_flush_) > 0.5) csv_.flush(), last_flush_ = Clock::now();
    }
    if (observer_) observer_->row(t, kept_.data());
    ++rows_;
    progress_.update(t);
  }

  // The writer's columns at a static equilibrium (summary.json's static and DAF).
  void set_static(double t, const std::vector<double>& y) {
    sys_.sample(t, y.data(), channels_, row_.data());
    for (std::size_t j = 0; j < keep_.size(); ++j) static_[j] = row_[keep_[j]];
  }
  void attach(std::unique_ptr<Hdf5Results> h5, std::unique_ptr<VtkSeries> vtk) {
    h5_ = std::move(h5), vtk_ = std::move(vtk);
  }
  Hdf5Results* hdf5() { return h5_.get(); }
  VtkSeries* vtk() { return vtk_.get(); }
  EventDetectors& events() { return events_; }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<std::string>& units() const { return units_; }

  // What it has written and taken in, for checkpoints (the file flushed first).
  nlohmann::json state() {
    if (csv_on_) csv_.flush();
    nlohmann::json stats = nlohmann::json::array();
    for (const auto& c : stats_) stats.push_back(c.state());
    return {{"rows", rows_}, {"csv_bytes", csv_on_ ? (long long)csv_.tellp() : 0LL}, {"columns", names_},
            {"stats", stats}, {"static", static_}, {"events", events_.state()}};
  }
  bool restore(const nlohmann::json& s) {
    try {
      if (s.at("columns").get<std::vector<std::string>>() != names_) return false;
      rows_ = s.at("rows").get<long>();
      static_ = s.at("static").get<std::vector<double>>();
      const auto& stats = s.at("stats");
      if (stats.size() != stats_.size() || static_.size() != names_.size()) return false;
      for (std::size_t j = 0; j < stats_.size(); ++j)
        if (!stats_[j].restore(stats[j].get<std::vector<double>>())) return false;
      if (!events_.restore(s.value("events", nlohmann::json()))) return false;
    } catch (const nlohmann::json::exception&) {
      return false;
    }
    return true;
  }

  void close() {
    if (csv_on_) csv_.flush();
    if (vtk_) vtk_->close();
  }
  bool good() const { return !csv_on_ || csv_.good(); }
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
      if (stats_[j].n > 0) out[names_[j]] = stats_[j].to_json(static_[j], irregular_);
    }
    return out;
  }

 private:
  System& sys_;
  Progress& progress_;
  RangeRecorder& ranges_;
  RowObserver* observer_;  // also sees each row (kept_, as written)
  std::vector<const Channel*> channels_;
  std::vector<int> keep_;
  std::vector<std::string> names_;
  std::size_t all_columns_ = 0;
  std::vector<double> row_;
  std::vector<ColumnStats> stats_;
  std::vector<std::string> units_;
  std::vector<double> kept_, static_;  // this sample's columns; their values at the last static equilibrium
  bool irregular_ = false;             // more than one wave component: Tz and the most probable extremes
  bool csv_on_ = true;
  std::unique_ptr<Hdf5Results> h5_;
  std::unique_ptr<VtkSeries> vtk_;
  std::ofstream csv_;
  Clock::time_point last_flush_;
  long rows_ = 0;
  EventDetectors events_;  // output.events, on the rows of the dynamic stages
};

// static.json: every column of every channel at the equilibrium (also into results.h5).
void write_static(System& sys, double t, const std::vector<double>& y, const std::filesystem::path& dir,
                  Hdf5Results* h5 = nullptr) {
  const Model& m = sys.model();
  std::vector<const Channel*> all;
  int width = 0;
  for (const auto& c : m.channels) all.push_back(&c), width += c.size;
  std::vector<double> row(width);
  sys.sample(t, y.data(), all, row.data());
  nlohmann::json out = nlohmann::json::object();
  std::vector<std::string> names, units;
  int col = 0;
  for (const Channel* c : all)
    for (const auto& name : column_names(*c)) out[name] = row[col++], names.push_back(name), units.push_back(c->unit);
  std::ofstream(dir / "static.json") << out.dump(2) << '\n';
  if (h5) h5->set_static(std::move(names), std::move(units), std::move(row));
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

namespace {
// Rows of timeseries.csv: one per output interval of the dynamic stages,
// one per static stage, one at the start.
double output_rows(const Model& model) {
  double rows = 1;
  for (const auto& st : model.stages)
    rows += st.kind == Stage::Kind::Dynamic ? std::max(0.0, st.t_end) / model.output_dt : 1.0;
  return rows;
}
// Its columns: time and the components of the channels chosen (as ResultWriter picks them).
long output_columns(const Model& model) {
  long columns = 1;
  if (model.output_channels.empty())
    for (const auto& c : model.channels) columns += c.size;
  for (const auto& w : model.output_channels)
    for (const auto& c : model.channels) {
      if (c.name == w) columns += c.size;
      if (c.size > 1)
        for (const auto& col : column_names(c)) columns += col == w;
    }
  return columns;
}
}  // namespace

double estimated_output_bytes(const Model& model) { return output_rows(model) * double(output_columns(model)) * 16.0; }

namespace {
// Peak resident memory of this process so far (Linux: ru_maxrss in KiB).
double peak_memory_mb() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return -1;
  return double(u.ru_maxrss) / 1024.0;
}
// The runner's checkpoints: run_stages's point, saved with the results so far (save).
class RunCheckpoints : public Checkpointer {
 public:
  RunCheckpoints(double every, std::function<void(const RunPoint&)> save) : every_(every), save_(std::move(save)) {}
  double every() const override { return every_; }
  void save(const RunPoint& p) override { save_(p); }

 private:
  double every_;
  std::function<void(const RunPoint&)> save_;
};
}  // namespace

int run_model(const Model& model, const RunOptions& opt) {
  std::ostream& log = opt.log ? *opt.log : std::cerr;
  if (!step_is_stable(model, opt.force, log)) return 2;
  if (const double bytes = estimated_output_bytes(model); bytes > kMaxOutputBytes) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                 "offdyn: %s: the run would write about %.3g GB to timeseries.csv (%.3g rows at output.dt = %g s, "
                 "%ld columns); the limit is %.3g GB. Raise output.dt, list output.channels, shorten t_end, or "
                 "--force to write it anyway.\n",
                 opt.force ? "warning" : "error", bytes / 1e9, output_rows(model), model.output_dt,
                 output_columns(model), kMaxOutputBytes / 1e9);
    log << msg;
    if (!opt.force) return 2;
  }
  {  // a format this build lacks: said before anything is written
    std::string err;
    if (opt.hdf5 && !Hdf5Results::available()) Hdf5Results::open({}, {}, {}, err);
    if (!err.empty()) log << "offdyn: error: --format hdf5: " << err << '\n';
    const bool vtk = (opt.vtk || model.vtk.enabled) && !VtkSeries::available();
    if (vtk) {
      std::string verr;
      VtkSeries::open(model, {}, verr);
      log << "offdyn: error: " << (opt.vtk ? "--vtk" : "/output/vtk") << ": " << verr << '\n';
    }
    if (!err.empty() || vtk) return 2;
  }
  if ((model.checkpoint_every > 0 || opt.resume) && (opt.hdf5 || opt.vtk || model.vtk.enabled || !opt.csv)) {
    log << "offdyn: error: checkpoints and resumed runs write timeseries.csv and ranges.csv only (not --format hdf5 "
           "or a ParaView series yet)\n";
    return 2;
  }
  // A resumed run: its checkpoint, checked against this model before anything is written.
  nlohmann::json ck = nlohmann::json::object();
  RunPoint resume_point;
  if (opt.resume) {
    std::string err;
    if (!read_checkpoint(opt.out_dir, ck, err) || !from_json(ck.value("run", nlohmann::json()), resume_point, err)) {
      log << "offdyn: error: --resume: " << err << '\n';
      return 2;
    }
    if (ck.value("fingerprint", "") != model.fingerprint) {
      log << "offdyn: error: --resume: the checkpoint in '" << opt.out_dir.string() << "' was written by another "
          << "scene, case or set of options (scene '" << ck.value("scene", "") << "', case '" << ck.value("case", "")
          << "'; fingerprint " << ck.value("fingerprint", "") << ", this run's " << model.fingerprint
          << "): run it with the command that wrote it, plus --resume\n";
      return 2;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) {
    log << "offdyn: cannot create output folder '" << opt.out_dir.string()
              << "': " << ec.message() << '\n';
    return 2;
  }
  if (!opt.resume) {  // files an earlier run left in the folder must not pass for this run's
    for (const char* f : {"summary.json", "static.json", "ranges.csv", "results.h5", kCheckpointFile})
      std::filesystem::remove(opt.out_dir / f, ec);
    for (const auto& entry : std::filesystem::directory_iterator(opt.out_dir, ec)) {  // ranges_NAME.csv (ranges.cpp)
      const std::string f = entry.path().filename().string();
      if (f.rfind("ranges_", 0) == 0 && f.size() > 11 && f.compare(f.size() - 4, 4, ".csv") == 0)
        std::filesystem::remove(entry.path(), ec);
    }
  }
  System sys(model);
  std::vector<double> y = sys.initial_state();
  double t = 0;
  const FreedomCount freedoms = count_freedoms(sys, t, y.data());  // at the start, before any stage switches a joint
  if (opt.resume) {
    const RunPoint& p = resume_point;
    if (p.y.size() != y.size() || p.history.size() != sys.history().size() || p.stage < 0 ||
        std::size_t(p.stage) >= model.stages.size() || p.stage_starts.size() < std::size_t(p.stage) + p.begun) {
      log << "offdyn: error: --resume: the checkpoint's state does not fit this model\n";
      return 2;
    }
    y = p.y, t = p.t;
  }
  const double t_last = model.stages.empty() ? 0 : [&] {
    double s = 0;
    for (const auto& st : model.stages) s += st.t_end;
    return s;
  }();
  Progress progress(opt.quiet, 0, t_last);
  RangeRecorder ranges(model);
  const nlohmann::json written = ck.value("writer", nlohmann::json::object());
  ResultWriter writer(sys, opt.out_dir, progress, ranges, opt.csv, opt.observer,
                      opt.resume ? written.value("csv_bytes", 0LL) : -1);
  if (!writer.good()) {
    log << "offdyn: cannot write to '" << opt.out_dir.string() << "'\n";
    return 2;
  }
  if (opt.resume && (!writer.restore(written) || !ranges.restore(ck.value("ranges", nlohmann::json())))) {
    log << "offdyn: error: --resume: the checkpoint's results do not fit this run's columns and lines\n";
    return 2;
  }
  {  // the other formats: a build without their library says so (exit 2)
    std::string err;
    std::unique_ptr<Hdf5Results> h5;
    std::unique_ptr<VtkSeries> vtk;
    long rows = 1;  // expected: every output interval of the dynamic stages, and each stage's end
    for (const auto& st : model.stages) rows += 1 + (st.kind == Stage::Kind::Dynamic ? long(st.t_end / model.output_dt) : 0);
    if (opt.hdf5 && !(h5 = Hdf5Results::open(opt.out_dir / "results.h5", writer.names(), writer.units(), err, rows))) {
      log << "offdyn: error: --format hdf5: " << err << '\n';
      return 2;
    }
    if ((opt.vtk || model.vtk.enabled) && !(vtk = VtkSeries::open(model, opt.out_dir, err))) {
      log << "offdyn: error: " << (opt.vtk ? "--vtk" : "/output/vtk") << ": " << err << '\n';
      return 2;
    }
    writer.attach(std::move(h5), std::move(vtk));
  }
  nlohmann::json stages = opt.resume ? ck.value("stages", nlohmann::json::array()) : nlohmann::json::array();
  for (const auto& n : model.notes) log << "offdyn: " << n << '\n';
  int code = 0;
  std::string failure;
  double interrupted_at = 0;
  bool wall_limit = false;
  const auto wall0 = Clock::now();
  const double wall_before = opt.resume ? ck.value("wall_seconds", 0.0) : 0.0;  // of the runs before
  // Checkpoints: the run's point and everything the result files have taken in.
  long checkpoints_written = 0;
  std::string checkpoint_error;
  RunCheckpoints checkpoints(model.checkpoint_every, [&](const RunPoint& p) {
    const nlohmann::json doc = {{"version", kCheckpointVersion}, {"fingerprint", model.fingerprint},
                                {"scene", opt.scene_file},       {"case", opt.case_name},
                                {"run", to_json(p)},             {"writer", writer.state()},
                                {"ranges", ranges.state()},      {"stages", stages},
                                {"wall_seconds", wall_before + seconds_since(wall0)}};
    std::string err;
    if (write_checkpoint(opt.out_dir, doc, err)) {
      ++checkpoints_written;
    } else if (checkpoint_error.empty()) {  // said once; the run goes on (its results are not lost)
      checkpoint_error = err;
      log << "offdyn: warning: checkpoint not written: " << err << '\n';
    }
  });
  run_stages(model, sys, y, t, writer, [&](const Stage& st, const StageOutcome& o) {
    writer.events().stage_break();
    wall_limit = wall_limit || o.wall_limit;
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
      writer.set_static(o.t_end, y);
      write_static(sys, o.t_end, y, opt.out_dir, writer.hdf5());  // leaves the outputs of the equilibrium in the workspace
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
  }, opt.strict, opt.max_wall, model.checkpoint_every > 0 ? &checkpoints : nullptr, opt.resume ? &resume_point : nullptr);
  const bool interrupted = code == kExitInterrupted;
  // Statics only: one row at the equilibrium (not where a stop left y: mid-step).
  if (writer.rows() == 0 && !interrupted) writer.events().stop(), writer.sample(t, y.data());
  writer.close();
  if (!ranges.empty()) {
    if (!interrupted && (model.stages.empty() || model.stages.back().kind == Stage::Kind::Dynamic)) {
      sys.sample(t, y.data(), {}, nullptr);
      ranges.snapshot("end", t, sys.workspace().outputs.data());
    }
    if (opt.csv) ranges.write(opt.out_dir / "ranges.csv");
  }
  const char* status = code == 0 ? "ok" : interrupted ? "interrupted" : "failed";
  if (Hdf5Results* h5 = writer.hdf5()) h5->close(&ranges, opt.scene_file, opt.case_name, status);
  progress.done();
  nlohmann::json summary = {{"scene", opt.scene_file},
                            {"case", opt.case_name},
                            {"status", status},
                            {"notes", model.notes},
                            {"stages", stages},
                            {"rows", writer.rows()},
                            {"wall_seconds", wall_before + seconds_since(wall0)},
                            {"peak_memory_mb", peak_memory_mb()},
                            {"channels", writer.channel_summary()}};
  nlohmann::json units = nlohmann::json::object();  // by channel: plots and reports label with them
  for (const auto& c : model.channels) units[c.name] = c.unit;
  summary["units"] = units;
  nlohmann::json dof = {{"velocity_coordinates", freedoms.coordinates},
                        {"constraint_rows", freedoms.rows},
                        {"independent_rows", freedoms.independent_rows},
                        {"degrees_of_freedom", freedoms.dof()}};
  if (const Vec3 n = planar_normal(model); !n.isZero()) {
    dof["planar_normal"] = {n.x(), n.y(), n.z()};
    dof["planar_rows"] = freedoms.planar_rows;
  }
  summary["model"] = dof;
  if (!writer.events().empty()) summary["events"] = writer.events().summary();
  nlohmann::json files = nlohmann::json::array();  // what the run wrote besides summary.json (static.json aside)
  if (opt.csv) files.push_back("timeseries.csv");
  if (opt.csv && !ranges.empty()) files.push_back("ranges.csv");
  if (writer.hdf5()) files.push_back("results.h5");
  if (writer.vtk()) files.push_back("animation.pvd"), summary["vtk_frames"] = writer.vtk()->frames();
  if (model.checkpoint_every > 0) {
    summary["checkpoints"] = checkpoints_written;
    if (!checkpoint_error.empty()) summary["checkpoint_error"] = checkpoint_error;
  }
  if (opt.resume) summary["resumed_from"] = resume_point.t;  // simulated time of the checkpoint
  summary["files"] = files;
  if (interrupted) {
    summary["interrupted_at"] = interrupted_at;  // simulated time of the last row written
    summary["signal"] = signal_name(stop_signal());
  } else if (code != 0) {
    summary["error"] = failure;
    if (wall_limit) summary["max_wall_reached"] = true;
  }
  if (const auto bad = writer.non_finite_columns(); !bad.empty()) {
    log << "offdyn: warning: " << bad.size() << " column(s) hold non-finite samples (their min, max and mean "
              << "in summary.json are null), first '" << bad.front() << "'\n";
  }
  std::ofstream(opt.out_dir / "summary.json") << summary.dump(2) << '\n';
  for (const auto& line : writer.events().report_lines()) log << "offdyn: " << line << '\n';
  if (interrupted) {
    log << "offdyn: " << failure << " (" << signal_name(stop_signal()) << "); results up to then are in "
              << opt.out_dir.string() << "/\n";
  } else if (code != 0) {
    log << "offdyn: analysis failed: " << failure << "\n"
              << "offdyn: results up to the failure are in " << opt.out_dir.string() << "/\n";
  } else if (!opt.quiet) {
    log << "offdyn: wrote " << writer.rows() << " rows to "
              << (opt.out_dir / (opt.csv ? "timeseries.csv" : "results.h5")).string() << " and summary.json";
    if (opt.csv && opt.hdf5) log << " (and results.h5)";
    if (writer.vtk()) log << ", " << writer.vtk()->frames() << " frames to animation.pvd";
    log << '\n';
  }
  return code;
}

}  // namespace offdyn
