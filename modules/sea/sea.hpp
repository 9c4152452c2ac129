// The sea module's Environment: water, a current profile, waves (regular or
// synthesised from a spectrum), the seabed and the wind.
#pragma once
#include <vector>

#include "engine/environment.hpp"
#include "engine/registry.hpp"
#include "modules/sea/waves.hpp"

namespace offdyn {

// Current speed against height above the still water level: piecewise
// linear through (zeta, speed) points (constant beyond the ends), or a power
// law U0 ((zeta + d) / d)^alpha.
struct CurrentProfile {
  std::vector<std::pair<double, double>> points;  // sorted by zeta
  double power_speed = 0, power_exponent = 0;
  bool power_law = false;
  double direction = 0;  // where it goes to [rad]

  double speed(double zeta, double depth) const;
};

struct WindField {
  double speed = 0, direction = 0;
  double reference_height = 10, exponent = 0;  // U(h) = speed (h / reference_height)^exponent
};

class Sea : public Environment {
 public:
  WaveField waves;
  CurrentProfile current;
  WindField wind_field;

  double elevation(double x, double y, double t) const override;
  FluidSample water_at(const Vec3& x, double t, double eta) const override;
  bool uniform_water() const override { return waves.empty() && !current.power_law && current.points.size() <= 1; }
  Vec3 wind(const Vec3& x, double t) const override;
  const std::vector<WaveComponent>& wave_components() const override { return waves.components(); }
  void wave_ramp(double t, double r[3]) const override { waves.ramp(t, r); }
};

// Registers the "environment" object of scenes.
void register_sea(Registry& reg);

}  // namespace offdyn
