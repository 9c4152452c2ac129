// `offdyn surrogate train`: samples the static equilibrium of a scene over a
// box of its parameters (the scene's `surrogate_training` block), writes the
// table samples.csv and trains a network on it with
// scripts/train_surrogate.py (scikit-learn), giving net.json for the
// `surrogate` element (docs/surrogate.md).
#pragma once
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/registry.hpp"
#include "engine/scene.hpp"

namespace offdyn::study {

struct SurrogateOptions {
  std::string scene_arg;   // the scene as named on the command line (messages)
  std::string case_name;
  std::filesystem::path out;  // net.json; samples.csv goes beside it
  int samples = 0;            // 0: the block's
  std::vector<int> hidden;    // empty: the block's
  int seed = -1;              // -1: the block's
  int jobs = 0;               // processes at a time (0: all cores)
  bool quiet = false;
};

// The block as read and checked against the scene.
struct TrainingPlan {
  struct Input {
    std::string name, parameter;
    double min = 0, max = 0;
  };
  struct Output {
    std::string name, column;
  };
  std::vector<Input> inputs;
  std::vector<Output> outputs;
  int samples = 300, seed = 1;
  std::vector<int> hidden = {16, 16};
  double validation = 0.2;
};

// Latin-hypercube points in the box (n rows of one value per input):
// each input's range is cut into n equal strata, each stratum used once, at a
// uniformly random place inside it, the strata of the inputs paired by
// random permutations. Seeded: the same seed gives the same points.
std::vector<std::vector<double>> latin_hypercube(const TrainingPlan& plan, int n, unsigned long long seed);

// The result of the sampling: the rows (inputs then outputs) of the samples
// whose statics converged, and the messages of those that did not.
struct SampleTable {
  std::vector<std::vector<double>> rows;
  std::vector<std::string> failures;  // "sample 7 (a=0.3, b=2): why"
  double wall_seconds = 0;
};

// The command: exit 0, 2 bad input (the block, the scene or the options;
// nothing run), 3 too many samples failed (> 10 %) or the training failed,
// 130 interrupted.
int surrogate_train_command(const Registry& reg, const SceneFile& scene, const SurrogateOptions& opt,
                            std::ostream& out, std::ostream& err);

}  // namespace offdyn::study
