// What force elements and motions may ask of the surroundings: water
// (density, depth, level), the fluid velocity, acceleration, dynamic pressure
// and surface elevation at a point and time (waves plus current), the wind,
// the seabed and the wave components that drive RAO motions. The engine
// knows only this interface; the sea module (modules/sea) implements it.
// The base class is calm water with no current and no wind.
#pragma once
#include <limits>
#include <vector>

#include "engine/math.hpp"

namespace offdyn {

// The water at one point and time. Above the instantaneous surface the point
// is dry: velocity, acceleration and pressure are zero.
struct FluidSample {
  Vec3 velocity = Vec3::Zero();      // waves + current, world
  Vec3 acceleration = Vec3::Zero();  // local (linear theory) wave acceleration
  double pressure = 0;               // dynamic wave pressure (hydrostatic excluded) [Pa]
  double elevation = 0;              // surface elevation above the still water level at (x, y) [m]
  bool wet = false;                  // the point is below the instantaneous surface
};

// One regular component of the sea: elevation a cos(omega t - k.(x, y) + phase),
// k = wavenumber (cos dir, sin dir), dir the direction the wave goes to.
struct WaveComponent {
  double amplitude = 0, omega = 0, wavenumber = 0, direction = 0, phase = 0;
};

struct SeabedSettings {
  double stiffness = 0;  // per metre of line per metre of penetration [N/m^2]
  double damping = 0;    // per metre of line [N s/m^2]
  double friction_axial = 0, friction_lateral = 0;  // Coulomb coefficients
  double slip_velocity = 0.01;  // regularisation of friction below this sliding speed [m/s]
};

class Environment {
 public:
  virtual ~Environment() = default;
  double water_density = 1025;
  double water_depth = std::numeric_limits<double>::infinity();  // below the still water level
  double water_level = 0;                                        // z of the still water level
  double air_density = 1.225;
  SeabedSettings seabed;

  double seabed_z() const { return water_level - water_depth; }
  // Surface elevation above the still water level at (x, y).
  virtual double elevation(double x, double y, double t) const { return 0; }
  virtual FluidSample water(const Vec3& x, double t) const { return water_at(x, t, elevation(x.x(), x.y(), t)); }
  // The same with the surface elevation at (x, y) already known (saves its
  // evaluation when an element has just computed it nearby).
  virtual FluidSample water_at(const Vec3& x, double t, double eta) const {
    FluidSample s;
    s.elevation = eta;
    s.wet = x.z() < water_level + eta;
    return s;
  }
  // True where the water's velocity and acceleration under the surface are
  // the same everywhere at a time (no waves, a uniform current): elements
  // then need no spatial gradient of them for their Jacobians. False unless
  // an environment knows better (Sea does), so that one that overrides
  // water_at() with waves gets the gradients.
  virtual bool uniform_water() const { return false; }
  virtual Vec3 wind(const Vec3& x, double t) const { return Vec3::Zero(); }
  // The regular components of the sea state and the fade-in factor with its
  // two time derivatives (for vessel motions computed from RAOs).
  virtual const std::vector<WaveComponent>& wave_components() const { return none_; }
  virtual void wave_ramp(double t, double r[3]) const { r[0] = 1, r[1] = r[2] = 0; }

 private:
  std::vector<WaveComponent> none_;
};

}  // namespace offdyn
