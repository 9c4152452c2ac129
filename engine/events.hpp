// output.events: threshold detectors on output columns (a line going slack,
// a reel arrested abruptly, a hoist overloaded), reported in summary.json
// with the time and extreme of each episode.
//
// A detector watches one column (as timeseries.csv names it) at the output
// samples of the dynamic stages, whether or not output.channels writes that
// column: the writer samples the detectors' channels along with its own and
// hands the row over (ResultWriter in engine/runner.cpp). Static stages are
// not evaluated. An episode begins where the value (or its rate, the
// difference quotient of consecutive samples, placed at their midpoint)
// crosses the threshold and ends where it is back past `clear`; both times
// are interpolated linearly between the two samples around the crossing, so
// they are good to O(dt^2) where the signal is smooth, but an excursion
// between two samples is not seen. Rates and interpolation never reach
// across a stage boundary (a static stage may move the state at one time).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/model.hpp"
#include "engine/params.hpp"

namespace offdyn {

// The keys of one detector (the scene's output.events items).
std::vector<ParamSpec> event_fields();

// Reads output.events (`out` is the output object's reader) into m.events
// once m.channels is complete (after output.sums). Problems go to the
// reader's Diagnostics with their pointers; a column of an item that failed
// to build (`failed`) is a consequence, not reported again.
void read_events(Model& m, const ParamReader& out, const std::function<bool(const std::string&)>& failed);

class EventDetectors {
 public:
  static constexpr std::size_t kMaxEpisodes = 1000;  // stored per detector; the count stays exact

  explicit EventDetectors(const Model& m);
  bool empty() const { return dets_.empty(); }
  // The channels the detectors read; bind() then gives each one's first
  // column in the rows passed to observe().
  std::vector<const Channel*> channels() const;
  void bind(const std::function<int(const Channel*)>& first_column);
  // An output sample of a dynamic stage.
  void observe(double t, const double* row);
  // A stage ended: the next sample starts afresh (no rate, no interpolation across).
  void stage_break();
  // Samples that follow (a statics-only run's single row) are not evaluated.
  void stop() { stopped_ = true; }

  nlohmann::json summary() const;  // summary.json's "events"
  // "event slack: 2 episodes, first at 12.3 s (E.tension below 1000)", one per detector that saw any.
  std::vector<std::string> report_lines() const;
  // Checkpoints: what the detectors have taken in; restore() is false where
  // the state is not of these detectors (null: none, right for no detectors).
  nlohmann::json state() const;
  bool restore(const nlohmann::json& s);

  struct Episode {
    double start = 0, end = 0, extreme = 0, extreme_time = 0;
  };
  struct Point {
    double t = 0, v = 0;
    bool valid = false;
  };
  struct Detector {
    EventSpec spec;
    const Channel* channel = nullptr;
    int column = -1;          // in the observed rows
    Point raw, prev;          // the last sample (rates); the last point fed to the condition
    bool active = false;      // an episode going on: `current`
    Episode current;
    double last_t = 0;        // of the last sample observed (an open episode lasts until then)
    long samples = 0;         // observed (the output samples of the dynamic stages)
    long count = 0;           // episodes reported (closed, at least min_duration long)
    double total = 0;         // their summed duration
    std::vector<Episode> episodes;  // the first kMaxEpisodes of them
  };

 private:
  void feed(Detector& d, double t, double v);
  std::vector<Detector> dets_;
  bool stopped_ = false;
};

}  // namespace offdyn
