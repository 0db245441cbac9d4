#pragma once
/// @file battery.hpp
/// A lithium-polymer battery feeding the rotors (docs/model.md, "The battery").
///
/// Open-circuit voltage V_oc(s) per cell, a table against state of charge s in [0, 1]
/// (linear between entries), times the cell count; a pack internal resistance R. The
/// battery supplies the electrical power P_e = P_shaft / efficiency + P_avionics, where
/// P_shaft = km sum(w_i^3) (rotor_power). The current solves P_e = (V_oc - I R) I:
/// I = (V_oc - sqrt(V_oc^2 - 4 R P_e)) / (2 R); the voltage under load is V_oc - I R; the
/// charge falls by I dt. The battery is depleted when the loaded voltage falls below
/// cutoff x cells, when the charge runs out, or when no current can deliver P_e
/// (V_oc^2 < 4 R P_e: the voltage would collapse).

#include <string>
#include <vector>

namespace levysim {

struct BatteryParams {
  std::string name = "battery";
  double capacity = 0.25;  ///< A h (250 mAh)
  int cells = 1;           ///< in series
  /// Open-circuit voltage per cell (V) at the states of charge `soc` (fractions, rising
  /// from 0 to 1); the same length, at least two entries.
  std::vector<double> soc{0, 1};
  std::vector<double> ocv{3.3, 4.2};
  double resistance = 0.1;    ///< ohm, the whole pack
  double cutoff = 3.0;        ///< V per cell under load: below it the battery is depleted
  double efficiency = 0.5;    ///< shaft power / electrical power of motors and drivers
  double avionics_power = 0;  ///< W drawn by everything but the motors
  double initial_charge = 1;  ///< state of charge at the start, fraction
};

/// The Crazyflie 2.1's stock 250 mAh 1S LiPo and the efficiency of its brushed motors,
/// from Bitcraze's thrust-stand table (docs/model.md cites every figure).
BatteryParams crazyflie_battery();
/// A 3S 2200 mAh LiPo and brushless motors, for the 0.5 kg Hummingbird-class preset.
BatteryParams hummingbird_battery();

/// Open-circuit voltage of the pack at state of charge s (V), linear in the table.
double open_circuit_voltage(const BatteryParams& b, double s);

class Battery {
 public:
  explicit Battery(const BatteryParams& b);
  /// Draws the power for shaft power `shaft_power` (W) over dt (s). Returns false once the
  /// battery is depleted (it then stays depleted and draws nothing more).
  bool draw(double shaft_power, double dt);
  bool depleted() const { return depleted_; }
  double state_of_charge() const { return soc_; }          ///< fraction
  double voltage() const { return voltage_; }              ///< V under the last load
  double current() const { return current_; }              ///< A
  double energy() const { return energy_; }                ///< J drawn (electrical)
  double remaining() const { return soc_ * p_.capacity; }  ///< A h
  /// Why it is depleted ("3.00 V under load, below the 3.00 V cut-off"), once it is.
  const std::string& why() const { return why_; }
  const BatteryParams& params() const { return p_; }

 private:
  BatteryParams p_;
  double soc_, voltage_, current_ = 0, energy_ = 0;
  bool depleted_ = false;
  std::string why_;
};

}  // namespace levysim
