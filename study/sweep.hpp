// `offdyn sweep` and `offdyn limits`: many runs of one scene, each a case of
// the study's grid run through the same runner as `offdyn run`
// (engine/runner.hpp), on a local pool of processes or on MPI ranks.
#pragma once
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/registry.hpp"
#include "engine/scene.hpp"
#include "study/grid.hpp"

namespace offdyn::study {

struct StudyOptions {
  std::string scene_arg;               // the scene as named on the command line (messages)
  std::vector<std::string> grid;       // --grid arguments
  std::vector<std::string> cases;      // --cases
  std::vector<std::string> channels;   // --channels (table columns; default all)
  int jobs = 0;                        // -j (0: all cores)
  std::filesystem::path out_dir;
  bool gather = false;                 // MPI: send results to rank 0
  bool quiet = false;                  // no progress
};

struct LimitsOptions {
  std::string channel;  // the column whose maximum is limited
  double max = 0;
  std::string over;     // KEY=LO:HI
  double tol = 0;       // bisection stops when the bracket is this narrow (0: (HI-LO)/64)
};

// The finished state of one case, as its folder records it.
struct CaseResult {
  std::string status = "pending";  // ok, failed, interrupted, pending
  int exit_code = -1;
  double wall_s = 0;
  std::string message;
  json channels;  // summary.json's channel statistics (column -> {min, max, mean})
};

// Exit codes: 0 all cases ran (a failed case is a row of the table, not a
// failure of the sweep), 2 bad input (nothing run), 130 interrupted.
int sweep_command(const Registry& reg, const SceneFile& scene, const StudyOptions& opt);
int limits_command(const Registry& reg, const SceneFile& scene, const StudyOptions& opt, const LimitsOptions& lim);

// -- the machinery, shared by both commands (study/run_case.cpp, pool.cpp, mpi.cpp)

// Runs one case in this process into `dir` (stderr to dir/log.txt): the
// exit code of `offdyn run` on the scene the case resolves to.
int run_case_here(const Registry& reg, const SceneFile& scene, const Case& c, const std::filesystem::path& dir);
// The record a finished case leaves (case.json, result.json, summary.json); pending when unfinished or stale.
CaseResult read_case(const std::filesystem::path& dir, const Case& c);
void write_case_start(const std::filesystem::path& dir, const Case& c);
void write_case_result(const std::filesystem::path& dir, int exit_code, double wall_s, const std::string& crash = {});

// Who runs the cases: a local pool of processes, or the ranks of an MPI job.
class Dispatcher {
 public:
  virtual ~Dispatcher() = default;
  // Runs the cases (indices into `cases`, already ordered) into out_dir/LABEL;
  // false when interrupted.
  virtual bool run(const std::vector<Case>& cases, const std::vector<std::size_t>& todo,
                   const std::filesystem::path& out_dir) = 0;
  virtual int workers() const = 0;
};

// The progress over cases on stderr: a bar with the time left on a terminal,
// a line per case otherwise.
class CaseProgress {
 public:
  CaseProgress(bool quiet, std::size_t total, std::size_t already_done);
  void started(const std::string& label);
  void finished(const std::string& label, const std::string& status, double wall_s);
  void done();

 private:
  void draw();
  bool quiet_, tty_;
  std::size_t total_, skipped_, done_ = 0, failed_ = 0;
  double t0_;
  bool drawn_ = false;
};
void set_progress(CaseProgress* p);  // the dispatcher reports to it
CaseProgress* progress();

std::unique_ptr<Dispatcher> local_pool(const Registry& reg, const SceneFile& scene, int jobs);
// Under mpirun (and built with MPI): the MPI dispatcher on rank 0; other
// ranks serve cases until rank 0 is done and then `worker_exit` is set.
// Null when not launched by mpirun.
std::unique_ptr<Dispatcher> mpi_dispatcher(const Registry& reg, const SceneFile& scene, bool gather,
                                           bool& worker_exit);
bool built_with_mpi();

}  // namespace offdyn::study
