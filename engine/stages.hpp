// The analysis stages of a model run one after another from one state:
// each stage first switches its joints (System::begin_stage), then a static
// stage finds the equilibrium and a dynamic one integrates over its t_end,
// the next starting where it ended. The runner, `offdyn compare` and the
// tests all go through run_stages, so that they agree on what a scene does.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "engine/checkpoint.hpp"
#include "engine/integrator.hpp"
#include "engine/model.hpp"
#include "engine/system.hpp"

namespace offdyn {

struct StageOutcome {
  bool ok = true;
  bool interrupted = false;   // stopped by request_stop (ok is false; t_end: the last sample written)
  bool wall_limit = false;    // stopped at the run's wall-clock limit (ok is false; t_end: the last sample written)
  bool ran = false;           // false: begin_stage refused it (message says why)
  std::string message;        // why it failed, when not ok
  double t_start = 0, t_end = 0;  // static: the equilibrium's time; dynamic: where it stopped when not ok
  double wall_seconds = 0;
  std::vector<std::string> warnings;  // a doubtful result (a static stage's, a dynamic start with an impact)
  StaticResult statics;       // static stages
  SolverStats stats;          // dynamic stages
};

// Called after each stage that ran (also a failed one), and with ran false
// when begin_stage refused a stage.
using StageDone = std::function<void(const Stage&, const StageOutcome&)>;

// Interruption (Ctrl-C, SIGTERM). request_stop only stores into lock-free
// atomics, so a signal handler may call it. run_stages looks at the request
// after each output sample and before each stage, and stops there: the
// outcome is not ok, interrupted, with t_end the time of the last sample.
// A static stage is not interrupted inside (it stops before the next stage).
void request_stop(int signal_number = 0) noexcept;
bool stop_requested() noexcept;
int stop_signal() noexcept;  // the signal_number passed to request_stop
void clear_stop() noexcept;  // for tests, and for a program that runs again

// Runs every stage of `model` from (t, y), dynamic output to `sink`; stops
// at the first failure and returns its message ("" when all ran). A dynamic
// stage with t_end <= 0 is skipped. With `strict`, a stage that ends with a
// warning (StageOutcome::warnings) fails there. With max_wall > 0 (seconds
// of wall-clock time from the call), a run still going then stops after the
// next output sample (or before the next stage) as a failure with
// wall_limit set: the results so far are kept.
//
// Checkpoints (engine/checkpoint.hpp): with `checkpoints`, a dynamic stage
// whose solver writes them saves the run's point every checkpoints->every()
// simulated seconds and where a stop ends it, and every stage that ends
// well saves the point where the next begins. With `resume` (a point saved
// so, and y and t the state it holds), the run goes on from there: the
// stages before it are not run again, their joint switches are.
std::string run_stages(const Model& model, System& sys, std::vector<double>& y, double& t, OutputSink& sink,
                       const StageDone& done = {}, bool strict = false, double max_wall = 0,
                       Checkpointer* checkpoints = nullptr, const RunPoint* resume = nullptr);

}  // namespace offdyn
