// Runs the analysis stages of a compiled model and writes the results:
// timeseries.csv (streamed), summary.json, with a progress report on stderr.
#pragma once
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace offdyn {

// Sees every row run_model writes to timeseries.csv, on the running thread
// (the Python module keeps them in memory and checks for Ctrl-C there).
class RowObserver {
 public:
  virtual ~RowObserver() = default;
  virtual void columns(const std::vector<std::string>& names) = 0;  // once, before the first row
  virtual void row(double t, const double* values) = 0;              // one value per column
};

struct RunOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
  bool force = false;  // run even if a fixed step is above the stability limit
  bool strict = false; // a stage that ends with a warning fails the run (exit 3)
  bool csv = true;     // timeseries.csv and ranges.csv
  bool hdf5 = false;   // results.h5 (engine/hdf5_results.hpp)
  bool vtk = false;    // the ParaView series even without output.vtk (engine/vtk_series.hpp)
  std::string scene_file;
  std::string case_name;
  double max_wall = 0;  // seconds of wall-clock time; 0 = no limit (run_stages)
  bool resume = false;  // go on from the checkpoint in out_dir (engine/checkpoint.hpp)
  RowObserver* observer = nullptr;  // also sees the rows (not owned)
  std::ostream* log = nullptr;      // messages (notes, warnings, errors); null: stderr
};

// The size timeseries.csv would reach (bytes: rows of the dynamic stages at
// output.dt times the columns chosen, about 16 characters a value); a run
// estimated above kMaxOutputBytes is refused (exit 2) unless forced.
double estimated_output_bytes(const Model& model);
constexpr double kMaxOutputBytes = 2e9;

// Exit code of a run stopped by request_stop (engine/stages.hpp): 128 + SIGINT,
// as a shell reports a Ctrl-C, for SIGTERM too.
constexpr int kExitInterrupted = 130;

// Exit code: 0 success, 2 a fixed step above the stability limit (unless
// force) or a format this build lacks (HDF5, VTK), 3 analysis failed (message on stderr, results kept), 130
// interrupted (results up to the last sample kept, summary.json status
// "interrupted").
int run_model(const Model& model, const RunOptions& opt);

}  // namespace offdyn
