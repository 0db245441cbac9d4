#pragma once
/// @file wind.hpp
/// The air's velocity wind_W(t) (m/s, world frame): a mean, Dryden turbulence, discrete
/// 1 - cos gusts and a sinusoid, summed. Drawn from the trial's Wind stream, so turning
/// wind on never changes the Lévy draws.
///
/// Dryden (MIL-F-8785C, low altitude, h in feet clamped to [10, 1000]): length scales
/// L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; intensities sigma_w = 0.1 W20,
/// sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, with W20 (the wind at 20 ft) of
/// 15, 30, 45 knots for light, moderate and severe. Spectra for a vehicle moving at V
/// through frozen turbulence: longitudinal u, H(s) = sigma sqrt(2L/(pi V)) / (1 + (L/V) s);
/// lateral and vertical v, w, H(s) = sigma sqrt(L/(pi V)) (1 + sqrt(3)(L/V) s) / (1 + (L/V) s)^2.
/// u lies along the mean wind (or world x without one), v across it, w vertical.

#include <vector>

#include "levysim/core/rng.hpp"
#include "levysim/core/types.hpp"

namespace levysim {

enum class Turbulence { None, Light, Moderate, Severe, Custom };

/// A discrete gust: amplitude/2 (1 - cos(2 pi (t - start) / duration)) within
/// [start, start + duration], zero outside; peak `amplitude` at mid-gust.
struct GustDef {
  double start = 0;               ///< s
  double duration = 1;            ///< s
  Vec3 amplitude = Vec3::Zero();  ///< m/s
};

struct WindDef {
  Vec3 mean = Vec3::Zero();  ///< m/s: the air's velocity (where it moves towards)
  Turbulence turbulence = Turbulence::None;
  Vec3 sigma = Vec3::Zero();         ///< m/s (u, v, w); resolved from the level unless Custom
  Vec3 length_scale = Vec3::Zero();  ///< m (u, v, w); resolved from the altitude unless set
  double airspeed = 0;               ///< m/s: V in the spectra; 0 resolves to the cruise speed
  std::vector<GustDef> gusts;
  Vec3 sine_amplitude = Vec3::Zero();  ///< m/s
  double sine_period = 10;             ///< s

  bool any() const;
};

/// Dryden low-altitude sigmas and length scales (m/s, m) for a level at altitude h (m).
void dryden_low_altitude(Turbulence level, double altitude_m, Vec3& sigma, Vec3& length_scale);

class WindField {
 public:
  /// `wd` resolved (sigma, length scales, airspeed set). Turbulence starts in its
  /// stationary distribution.
  WindField(const WindDef& wd, std::uint64_t seed);

  /// The wind at time t, having advanced the turbulence by dt since the last call.
  Vec3 step(double t, double dt);
  /// The deterministic part at time t (mean, gusts, sine).
  Vec3 deterministic(double t) const;
  /// The current turbulence, world frame.
  Vec3 turbulence() const;

 private:
  WindDef def_;
  Rng rng_;
  Eigen::Matrix3d frame_;                 // columns: u, v, w axes in world
  double u_ = 0;                          // longitudinal state
  double a_[2] = {0, 0}, y_[2] = {0, 0};  // lateral, vertical: two-stage states
};

}  // namespace levysim
