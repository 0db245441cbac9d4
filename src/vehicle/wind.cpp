#include "levysim/vehicle/wind.hpp"

#include <cmath>
#include <numbers>

namespace levysim {

bool WindDef::any() const {
  return mean != Vec3::Zero() || turbulence != Turbulence::None || !gusts.empty() ||
         sine_amplitude != Vec3::Zero();
}

void dryden_low_altitude(Turbulence level, double altitude_m, Vec3& sigma, Vec3& L) {
  constexpr double ft = 0.3048, knot = 0.514444;
  const double h = std::clamp(altitude_m / ft, 10.0, 1000.0);  // feet
  const double w20 = level == Turbulence::Light ? 15 : level == Turbulence::Moderate ? 30 : 45;
  const double sw = 0.1 * w20 * knot;
  const double base = 0.177 + 0.000823 * h;
  const double su = sw / std::pow(base, 0.4);
  sigma = Vec3(su, su, sw);
  const double lu = h / std::pow(base, 1.2) * ft;
  L = Vec3(lu, lu, h * ft);
}

WindField::WindField(const WindDef& wd, std::uint64_t seed) : def_(wd), rng_(seed, Stream::Wind) {
  Vec3 u = Vec3::UnitX();
  const Vec3 horizontal(wd.mean.x(), wd.mean.y(), 0);
  if (horizontal.norm() > 1e-9) u = horizontal.normalized();
  frame_.col(0) = u;
  frame_.col(1) = Vec3::UnitZ().cross(u);
  frame_.col(2) = Vec3::UnitZ();
  if (wd.turbulence != Turbulence::None) {
    // Start stationary: u ~ N(0, sigma_u^2); for the two-stage filters, the first stage
    // ~ N(0, sigma^2 / 2) and the second started equal to it (a short transient).
    u_ = wd.sigma.x() * rng_.normal();
    for (int k = 0; k < 2; ++k) a_[k] = y_[k] = wd.sigma[k + 1] / std::sqrt(2.0) * rng_.normal();
  }
}

Vec3 WindField::deterministic(double t) const {
  Vec3 v = def_.mean;
  for (const auto& g : def_.gusts)
    if (t >= g.start && t <= g.start + g.duration)
      v += g.amplitude * 0.5 * (1 - std::cos(2 * std::numbers::pi * (t - g.start) / g.duration));
  if (def_.sine_amplitude != Vec3::Zero())
    v += def_.sine_amplitude * std::sin(2 * std::numbers::pi * t / def_.sine_period);
  return v;
}

Vec3 WindField::turbulence() const {
  if (def_.turbulence == Turbulence::None) return Vec3::Zero();
  // Output of the lateral form: y0 + sqrt(3) T y0' with y0' = (a - y0) / T.
  const double v = y_[0] + std::sqrt(3.0) * (a_[0] - y_[0]);
  const double w = y_[1] + std::sqrt(3.0) * (a_[1] - y_[1]);
  return frame_ * Vec3(u_, v, w);
}

Vec3 WindField::step(double t, double dt) {
  if (def_.turbulence != Turbulence::None && dt > 0) {
    const double V = def_.airspeed;
    // Longitudinal: an Ornstein-Uhlenbeck process, exact update, correlation time L/V.
    const double phi_u = std::exp(-dt * V / def_.length_scale.x());
    u_ = phi_u * u_ + def_.sigma.x() * std::sqrt(1 - phi_u * phi_u) * rng_.normal();
    // Lateral and vertical: white noise of intensity q = sigma^2 T through
    // (1 + sqrt(3) T s) / (1 + T s)^2 (output variance q / T = sigma^2), as two first-order
    // stages: the first an exact OU update (variance sigma^2 / 2), the second a
    // zero-order-hold lag.
    for (int k = 0; k < 2; ++k) {
      const double T = def_.length_scale[k + 1] / V;
      const double phi = std::exp(-dt / T);
      const double a_old = a_[k];
      a_[k] = phi * a_[k] +
              def_.sigma[k + 1] / std::sqrt(2.0) * std::sqrt(1 - phi * phi) * rng_.normal();
      y_[k] = phi * y_[k] + (1 - phi) * a_old;
    }
  }
  return deterministic(t) + turbulence();
}

}  // namespace levysim
