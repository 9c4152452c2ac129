// ranges.csv: values of array channels along a length (a line's tension,
// bending moment, ... against arc length) at chosen times, at the end of each
// stage, and their minimum and maximum over every output sample of the run.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/model.hpp"

namespace offdyn {

class RangeRecorder {
 public:
  explicit RangeRecorder(const Model& model);
  bool empty() const { return lines_.empty(); }
  // After an output sample at t: `outputs` are the element outputs (Workspace).
  void observe(double t, const double* outputs, double dt_out);
  // A snapshot labelled `kind` ("static", "end").
  void snapshot(const std::string& kind, double t, const double* outputs);
  void write(const std::filesystem::path& file) const;
  // What it has taken in (envelopes, snapshots, range times taken), for
  // checkpoints; restore() is false where the state is not of this model.
  nlohmann::json state() const;
  bool restore(const nlohmann::json& s);

  struct Line {
    std::string name;
    std::vector<double> s;                // abscissa
    std::vector<std::string> quantities;  // channel quantities
    std::vector<int> offsets;             // into the outputs
    std::vector<std::vector<double>> lo, hi;
  };
  struct Snapshot {
    std::string kind;
    double t;
    std::vector<std::vector<std::vector<double>>> values;  // [line][quantity][k]
  };
  // What write() writes, for the other result formats (HDF5).
  const std::vector<Line>& lines() const { return lines_; }
  const std::vector<Snapshot>& snapshots() const { return snaps_; }

 private:
  std::vector<Line> lines_;
  std::vector<Snapshot> snaps_;
  std::vector<double> times_;
  std::vector<char> taken_;
};

}  // namespace offdyn
