// Runs the analysis stages of a compiled model and writes the results:
// timeseries.csv (streamed), summary.json, with a progress report on stderr.
#pragma once
#include <filesystem>
#include <string>

#include "engine/model.hpp"

namespace offdyn {

struct RunOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
  std::string scene_file;
  std::string case_name;
};

// Exit code: 0 success, 3 analysis failed (message on stderr, results kept).
int run_model(const Model& model, const RunOptions& opt);

}  // namespace offdyn
