// Displacement RAO tables: per DOF (surge, sway, heave, roll, pitch, yaw) an
// amplitude per metre of wave amplitude and a phase, on a grid of wave
// frequencies and relative headings. Read from JSON or CSV, with an explicit
// conventions block; stored normalised (rad/s, rad, phase lead, rad/m).
#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/params.hpp"

namespace offdyn {

struct RaoConventions {
  bool phase_lag = false;          // "lag": x = |R| a cos(theta - eps); "lead": cos(theta + eps)
  bool phase_deg = true;           // phase units
  bool rotation_deg = true;        // rotational amplitudes in deg per metre of wave amplitude
  int frequency = 0;               // 0 rad/s, 1 Hz, 2 period [s]
  bool heading_coming_from = false;  // relative heading: where waves come from (else go to)
  bool symmetric_xz = false;       // port-starboard symmetry: table holds 0..180 deg only
  std::array<double, 3> reference_point{0, 0, 0};  // vessel axes, from the body's reference position
};

// Reads a conventions object; `file` holds keys from the table file, `scene`
// those given in the scene (which win). Every key must come from one of them.
std::optional<RaoConventions> read_conventions(const json& file, const json& scene, const std::string& ptr,
                                               Diagnostics& diag);

struct RaoSample {
  double amplitude = 0, phase = 0;  // per metre of wave amplitude (m or rad); phase lead [rad]
};

class RaoTable {
 public:
  static const char* const kDofs[6];
  // Reads a .json or .csv table; problems go to diag at ptr (the "rao" key).
  // The conventions are resolved against `scene_conventions`.
  static std::optional<RaoTable> read(const std::filesystem::path& file, const json& scene_conventions,
                                      const std::string& ptr, Diagnostics& diag);

  const RaoConventions& conventions() const { return conv_; }
  bool has(int dof) const { return present_[dof]; }
  // Bilinear in frequency and heading (amplitude and unwrapped phase), clamped
  // to the tabulated frequencies; heading periodic in 2 pi.
  // beta: relative heading in the table's convention [rad].
  RaoSample sample(int dof, double omega, double beta) const;
  const std::vector<double>& frequencies() const { return omega_; }  // rad/s, ascending
  const std::vector<double>& headings() const { return beta_; }      // rad, ascending in [0, 2 pi)

 private:
  RaoSample grid(int dof, std::size_t f, double beta) const;
  RaoConventions conv_;
  std::vector<double> omega_, beta_;
  bool present_[6] = {};
  std::vector<double> amp_[6], phase_[6];  // [f * nheadings + h]
  friend struct RaoTableBuilder;
};

}  // namespace offdyn
