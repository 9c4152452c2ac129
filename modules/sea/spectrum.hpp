// Wave spectra and the synthesis of an irregular sea from them: JONSWAP,
// Pierson-Moskowitz (ISSC) and user tables, discretised into regular
// components with random phases and jittered frequencies (so a record does
// not repeat), optionally spread over directions with cos^2s((theta-theta0)/2).
#pragma once
#include <functional>
#include <vector>

#include "engine/environment.hpp"

namespace offdyn {

// One-sided spectral density S(omega) [m^2 s / rad].
using Spectrum = std::function<double(double omega)>;

// Pierson-Moskowitz in terms of Hs and the peak frequency wp (DNV-RP-C205 eq. 3.5.5.1).
double pierson_moskowitz(double omega, double hs, double wp);
// JONSWAP shape (without the normalising factor): PM times gamma^r, sigma 0.07 / 0.09.
double jonswap_shape(double omega, double hs, double wp, double gamma);
// DNV-RP-C205 default peak enhancement from Tp / sqrt(Hs).
double dnv_gamma(double hs, double tp);

// Spectral moment m_n = integral omega^n S over [w0, w1] (trapezoidal, fine grid).
double spectral_moment(const Spectrum& s, int n, double w0, double w1);
// Frequencies below which the fractions q and 1-q of the energy lie.
std::pair<double, double> energy_range(const Spectrum& s, double w0, double w1, double q);

struct Synthesis {
  int components = 200;
  unsigned seed = 1;
  double omega_min = 0, omega_max = 0;  // the band discretised
  double direction = 0;                 // mean direction the waves go to [rad]
  double spreading_s = 0;               // 0: long-crested
  double target_variance = 0;           // > 0: amplitudes scaled to this m0 exactly
};

// Equal bands of width dw; in each a frequency drawn uniformly in the band, a
// phase uniform in [0, 2 pi) and (with spreading) a direction drawn from the
// spreading function; amplitude sqrt(2 S(omega) dw).
std::vector<WaveComponent> synthesise(const Spectrum& s, const Synthesis& how);

}  // namespace offdyn
