#include "levysim/vehicle/battery.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace levysim {
namespace {

// A LiPo cell's resting voltage against state of charge, the chart in wide use by
// hobby-battery makers (docs/model.md, "The battery").
const std::vector<double> kLipoSoc{0,    0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50,
                                   0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00};
const std::vector<double> kLipoOcv{3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84,
                                   3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20};

std::string volts(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

}  // namespace

BatteryParams crazyflie_battery() {
  BatteryParams b;
  b.name = "crazyflie_250mah_1s";
  b.capacity = 0.250;  // Bitcraze: the Crazyflie 2.1's stock 250 mAh LiPo
  b.cells = 1;
  b.soc = kLipoSoc;
  b.ocv = kLipoOcv;
  b.resistance = 0.15;  // assumed; docs/model.md gives the flight time's sensitivity to it
  b.cutoff = 3.0;       // the firmware's PM_BAT_CRITICAL_LOW_VOLTAGE
  // An affine fit, electrical = avionics + shaft / efficiency, to Bitcraze's thrust-stand
  // table (wiki.bitcraze.io, misc:investigations:thrust: 1.6 to 32.8 g, current and
  // voltage), with the shaft power of this model's kf and km at each thrust.
  b.efficiency = 0.452;
  b.avionics_power = 2.07;
  return b;
}

BatteryParams hummingbird_battery() {
  BatteryParams b;
  b.name = "lipo_2100mah_3s";
  b.capacity = 2.1;  // AscTec's Hummingbird flies a 2100 mAh 3S pack
  b.cells = 3;
  b.soc = kLipoSoc;
  b.ocv = kLipoOcv;
  b.resistance = 0.06;   // assumed: about 20 milliohm a cell
  b.cutoff = 3.3;        // a common LiPo discharge floor
  b.efficiency = 0.75;   // assumed for brushless motors and their drivers
  b.avionics_power = 5;  // assumed: autopilot, radio and sensors
  return b;
}

double open_circuit_voltage(const BatteryParams& b, double s) {
  s = std::clamp(s, b.soc.front(), b.soc.back());
  const auto it = std::upper_bound(b.soc.begin(), b.soc.end(), s);
  const std::size_t j = std::min<std::size_t>(
      b.soc.size() - 1, static_cast<std::size_t>(std::max<std::ptrdiff_t>(1, it - b.soc.begin())));
  const double s0 = b.soc[j - 1], s1 = b.soc[j];
  const double f = s1 > s0 ? (s - s0) / (s1 - s0) : 0.0;
  return b.cells * (b.ocv[j - 1] + f * (b.ocv[j] - b.ocv[j - 1]));
}

Battery::Battery(const BatteryParams& b) : p_(b), soc_(b.initial_charge) {
  if (b.soc.size() < 2 || b.soc.size() != b.ocv.size() || !(b.capacity > 0) || b.cells < 1 ||
      !(b.efficiency > 0))
    throw std::invalid_argument(
        "Battery: needs soc and ocv tables of one length (at least 2), a positive capacity, "
        "cells and efficiency");
  voltage_ = open_circuit_voltage(p_, soc_);
}

bool Battery::draw(double shaft_power, double dt) {
  if (depleted_) return false;
  const double power = std::max(0.0, shaft_power) / p_.efficiency + p_.avionics_power;
  const double v_oc = open_circuit_voltage(p_, soc_);
  const double disc = v_oc * v_oc - 4 * p_.resistance * power;
  if (disc < 0) {
    depleted_ = true;
    why_ = "the battery cannot deliver " + volts(power) + " W at " + volts(v_oc) +
           " V open-circuit (its voltage collapses)";
    return false;
  }
  // The smaller root: the larger would be a current beyond the power maximum.
  current_ = p_.resistance > 0 ? (v_oc - std::sqrt(disc)) / (2 * p_.resistance) : power / v_oc;
  voltage_ = v_oc - current_ * p_.resistance;
  energy_ += voltage_ * current_ * dt;
  soc_ -= current_ * dt / (3600 * p_.capacity);
  if (voltage_ < p_.cutoff * p_.cells) {
    soc_ = std::max(0.0, soc_);
    depleted_ = true;
    char b[128];
    std::snprintf(b, sizeof b,
                  "the voltage under load fell to the %.2f V cut-off, %.1f%% charge left",
                  p_.cutoff * p_.cells, 100 * std::max(0.0, soc_));
    why_ = b;
  } else if (soc_ <= 0) {
    soc_ = 0;
    depleted_ = true;
    why_ = "no charge left";
  }
  return !depleted_;
}

}  // namespace levysim
