// A line whose last end is wound on a reel (the reel-lay system of seed
// 9.3.3): the pipe still on the reel is stored, the part spanning from the
// reel is free rigid elements. The stored elements lie on the reel as chords
// of the winding circle (radius R about the reel's axis through the reel
// body's origin), each held fixed to the reel body, so the pipe's pull on
// the reel comes through the holds (a torque T R about the axis, exactly,
// with no penalty). The reel turns in its own joint (the scene's revolute);
// alpha is its turn in the unwinding sense since the start, counted over
// turns from the line's history (the committed angle, as the winch does in
// drum.hpp). Stored element j leaves the reel when its far end has passed
// the take-off point, at alpha = (j + 1) Delta, Delta the angle of one
// chord; the last stored element is never let go, and a reel turned past it
// stops the run (the stored pipe is used up). The release reads the
// committed angle only, so it happens at a step's end, never inside a step
// or a Newton iteration. An element once let go stays free (the release
// follows the largest committed turn): a reel turned back winds the free
// pipe's end round after it through the SDE, unheld, which is a fair model
// while the turn back stays within an element or so (the reel's surface is
// not a contact).
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "elements/drum.hpp"
#include "elements/joint.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {

struct ReelWinding {
  DrumLink link;        // frame (the vessel) and reel bodies, the axis, the winding radius; owner: the line
  int sense = 1;        // +1: unwinding turns the reel positively about the axis
  int stored = 0;       // elements on the reel at the start
  double delta = 0;     // angle of one chord at the winding radius
  int history_index = 0;  // where the angle's three history values sit in the line's history
  static constexpr int kHistory = 3;  // the turn over all turns, the raw angle, the largest turn so far

  // The largest turn in the unwinding sense at the last commit (what the
  // releases follow), or at the present state without a history.
  double committed_turn(const EvalContext& ctx) const {
    if (!ctx.history) return sense * link.raw_angle(ctx);
    return ctx.history[link.owner->history_offset + history_index + 2];
  }
  double turn(const EvalContext& ctx) const {
    if (!ctx.history) return sense * link.raw_angle(ctx);
    const double* h = ctx.history + link.owner->history_offset + history_index;
    return sense * (h[0] + DrumLink::wrap(link.raw_angle(ctx) - h[1]));
  }
  // Stored elements that have left the reel at the committed turn (the last one never does).
  int released(const EvalContext& ctx) const {
    const double a = committed_turn(ctx);
    const int k = a < delta ? 0 : int(std::floor(a / delta));
    return std::min(std::max(k, 0), stored - 1);
  }
  // The turn at which the stored pipe is used up (the last element's far end at the take-off point).
  double capacity() const { return stored * delta; }
  void init(const EvalContext& ctx, double* h) const { h[0] = 0, h[1] = link.raw_angle(ctx), h[2] = 0; }
  void commit(const EvalContext& ctx, double* h) const {
    const double a = h[0] + DrumLink::wrap(link.raw_angle(ctx) - h[1]);
    h[0] = a, h[1] = link.raw_angle(ctx), h[2] = std::max(h[2], sense * a);
  }
  // Empty, or why the run must stop: the stored pipe used up, or a turn too
  // large within one step to be counted.
  std::string fault(const EvalContext& ctx, const std::string& line) const;
};

// Stored element j held fixed to the reel until it has left it.
class ReelHold : public RigidJoint {
 public:
  const ReelWinding* reel = nullptr;
  int j = 0;
  bool last = false;
  bool enabled(const EvalContext& ctx) const override { return last || reel->released(ctx) <= j; }
};

// What the line's `reel` key asks for, read and checked against the line's
// free part (its last end must start at a take-off point of the reel,
// leaving it along the tangent).
struct ReelSetup {
  bool ok = false;
  ReelWinding winding;
  int reel_body = 0;
  Vec3 centre = Vec3::Zero(), axis = Vec3::UnitY();  // world at the start
  double radius = 0;
  std::vector<Vec3> nodes;    // the stored pipe's nodes after the take-off point
  std::vector<Quat> frames;   // each stored element's frame
  std::string pointer;
};
ReelSetup setup_reel(const ParamReader& r, const ParamReader& ends, ModelBuilder& b, const std::vector<Vec3>& nodes,
                     const Quat& last_frame, double l);
// The constraints `NAME.reel.J` holding the stored elements.
void add_reel_holds(ModelBuilder& b, const ReelSetup& s, const ReelWinding* winding, const std::string& name,
                    const std::vector<int>& stored_elems);
// The keys of `reel`.
std::vector<ParamSpec> reel_fields();

}  // namespace offdyn
