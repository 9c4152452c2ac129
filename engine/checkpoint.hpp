// Checkpoints (output.checkpoint_every) and resumed runs (`offdyn run
// --resume DIR`): everything a run needs to go on from a point as if it had
// never stopped, written atomically into the run folder.
//
// Two layers. RunPoint is where run_stages stands: the stage, the bodies'
// state, the elements' history variables, where each stage began (so that a
// resumed run switches its joints again exactly as they were switched) and
// the solver's own state (OutputSink::checkpoint). The runner adds what its
// result files have taken in so far (rows, column statistics, ranges, the
// stages' summaries) as a JSON object. Both go into one CBOR file (RFC 8949,
// through nlohmann::json): binary doubles, so every value comes back bit for
// bit, NaN and infinities included.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace offdyn {

struct StagePoint {
  double t = 0;
  std::vector<double> y;
};

struct RunPoint {
  int stage = 0;          // the stage going on, or the next to begin
  bool begun = false;     // false: at the start of `stage`, nothing of it done
  double t = 0;
  std::vector<double> y, history;
  std::vector<StagePoint> stage_starts;  // where each stage before `stage` (and `stage` when begun) began
  std::vector<double> solver;            // the solver's state (begun only)
};

// Receives the checkpoints of run_stages.
class Checkpointer {
 public:
  virtual ~Checkpointer() = default;
  virtual double every() const = 0;  // simulated seconds between checkpoints
  virtual void save(const RunPoint& p) = 0;
};

// The file in a run folder, and its format's version.
inline const char* kCheckpointFile = "checkpoint.cbor";
constexpr int kCheckpointVersion = 1;

nlohmann::json to_json(const RunPoint& p);
bool from_json(const nlohmann::json& j, RunPoint& p, std::string& err);

// Writes `doc` as CBOR to dir/checkpoint.cbor through a temporary file and
// a rename, so that a run killed while writing leaves the previous
// checkpoint whole. False (and err) when it cannot be written.
bool write_checkpoint(const std::filesystem::path& dir, const nlohmann::json& doc, std::string& err);
bool read_checkpoint(const std::filesystem::path& dir, nlohmann::json& doc, std::string& err);

// A 64-bit FNV-1a digest (hex) of a text: the compiled scene's
// fingerprint, so that a resume refuses a scene that has changed.
std::string fingerprint(const std::string& text);

}  // namespace offdyn
