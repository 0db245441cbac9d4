// The battery: its equations against analytic answers, the Crazyflie's hover time against
// the maker's figure, and energy-limited search through the world keys and outputs.
#include "levysim/vehicle/battery.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"
#include "levysim/physics/quadrotor.hpp"

namespace levysim {
namespace {

TEST(Battery, OpenCircuitVoltageFollowsTheTableLinearly) {
  const BatteryParams b = hummingbird_battery();  // 3 cells
  for (std::size_t i = 0; i < b.soc.size(); ++i)
    EXPECT_NEAR(open_circuit_voltage(b, b.soc[i]), 3 * b.ocv[i], 1e-12) << i;
  // Halfway between 0.50 (3.84 V) and 0.55 (3.85 V).
  EXPECT_NEAR(open_circuit_voltage(b, 0.525), 3 * 3.845, 1e-12);
  EXPECT_NEAR(open_circuit_voltage(b, 1.5), 3 * 4.20, 1e-12);  // clamped
  EXPECT_NEAR(open_circuit_voltage(b, -1), 3 * 3.27, 1e-12);
}

TEST(Battery, OneDrawBalancesPowerAndCharge) {
  BatteryParams b = crazyflie_battery();
  Battery bat(b);
  const double shaft = 2.4, dt = 0.01;
  const double pe = shaft / b.efficiency + b.avionics_power;
  const double v_oc = open_circuit_voltage(b, 1.0);
  ASSERT_TRUE(bat.draw(shaft, dt));
  // P_e = V I with V = V_oc - I R, and the charge falls by I dt.
  EXPECT_NEAR(bat.voltage() * bat.current(), pe, 1e-12 * pe);
  EXPECT_NEAR(bat.voltage(), v_oc - bat.current() * b.resistance, 1e-12);
  EXPECT_NEAR(1 - bat.state_of_charge(), bat.current() * dt / (3600 * b.capacity), 1e-15);
  EXPECT_NEAR(bat.energy(), pe * dt, 1e-12);
}

TEST(Battery, AFlatCellAtConstantPowerLastsCapacityTimesVoltsOverWatts) {
  // No resistance, a flat 3.7 V curve: the current is P / V and the time C V / P exactly.
  BatteryParams b;
  b.capacity = 0.5;
  b.cells = 2;
  b.soc = {0, 1};
  b.ocv = {3.7, 3.7};
  b.resistance = 0;
  b.cutoff = 3.0;
  b.efficiency = 0.5;
  b.avionics_power = 1;
  Battery bat(b);
  const double shaft = 10, dt = 0.001, pe = shaft / 0.5 + 1;
  double t = 0;
  while (bat.draw(shaft, dt)) t += dt;
  const double expected = b.capacity * 3600 * 7.4 / pe;
  EXPECT_NEAR(t, expected, 2 * dt) << bat.why();
  EXPECT_EQ(bat.why(), "no charge left");
  EXPECT_FALSE(bat.draw(shaft, dt));  // stays depleted
}

TEST(Battery, TooMuchPowerCollapsesTheVoltage) {
  BatteryParams b = crazyflie_battery();
  b.resistance = 1.0;  // V_oc^2 / 4R = 4.4 W at most
  Battery bat(b);
  EXPECT_FALSE(bat.draw(10, 0.001));
  EXPECT_NE(bat.why().find("cannot deliver"), std::string::npos) << bat.why();
}

// Hovers the Crazyflie on its stock battery until the battery is depleted; minutes.
double hover_minutes(const BatteryParams& b) {
  QuadrotorConfig c;
  c.vehicle = crazyflie();
  c.battery = b;
  QuadrotorSim sim(c, Vec3(0, 0, 1));
  Reference ref;
  ref.p = Vec3(0, 0, 1);
  while (!sim.battery_depleted() && sim.time() < 3600) sim.step(ref);
  return sim.time() / 60;
}

TEST(Battery, TheCrazyflieHoversForAboutItsMakersFlightTime) {
  // Bitcraze states 7 minutes of flight on the stock 250 mAh battery; the model's power
  // comes from Bitcraze's thrust-stand table (not from that figure). Within 15%.
  const double t = hover_minutes(crazyflie_battery());
  EXPECT_GT(t, 7 * 0.85);
  EXPECT_LT(t, 7 * 1.15);
  // The assumed internal resistance moves it little (docs/model.md gives these figures).
  BatteryParams lo = crazyflie_battery(), hi = crazyflie_battery();
  lo.resistance = 0.10;
  hi.resistance = 0.30;
  const double t_lo = hover_minutes(lo), t_hi = hover_minutes(hi);
  EXPECT_GT(t_lo, t);
  EXPECT_LT(t_hi, t);
  std::printf("Crazyflie hover: %.2f min (resistance 0.10 ohm: %.2f, 0.30 ohm: %.2f)\n", t, t_lo,
              t_hi);
}

World quad(std::vector<std::string> sets) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/quadrotor_two_clusters.yaml", sets);
}

std::string error_of(std::vector<std::string> sets) {
  try {
    quad(sets);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

TEST(Battery, TheWorldKeysResolveAndRefuseClearly) {
  register_quadrotor_agent();
  EXPECT_FALSE(quad({}).agent.battery);  // none by default: today's behaviour
  const World p = quad({"agent.battery=preset"});
  ASSERT_TRUE(p.agent.battery);
  EXPECT_EQ(p.agent.battery->name, "crazyflie_250mah_1s");
  EXPECT_DOUBLE_EQ(p.agent.battery->capacity, 0.25);
  // Inline keys go over the vehicle's own battery.
  const World big = quad({"agent.battery={capacity_mah: 350}"});
  EXPECT_DOUBLE_EQ(big.agent.battery->capacity, 0.35);
  EXPECT_DOUBLE_EQ(big.agent.battery->efficiency, crazyflie_battery().efficiency);
  const World h = quad({"agent.vehicle=hummingbird", "agent.battery=preset"});
  EXPECT_EQ(h.agent.battery->cells, 3);
  EXPECT_EQ(world_to_json(p)["agent"]["battery"]["capacity_mah"], 250.0);
  EXPECT_EQ(world_to_json(quad({}))["agent"]["battery"], "none");
  // Each refused at the key the user wrote, with what is wrong (not finite, wrapped,
  // misnamed, out of range).
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"agent.vehicle={preset: crazyflie, battery: none}", "agent.battery=preset"},
       "agent.battery: is preset, but the vehicle 'crazyflie' has no battery"},
      {{"agent.battery={ocv: [3.0, 4.0, 4.2]}"}, "agent.battery.ocv: has 3"},
      {{"agent.battery={efficiency: 1.5}"}, "agent.battery.efficiency"},
      {{"agent.battery={capacity_mh: 5}"}, "capacity_mah"},
      {{"agent.battery=full"}, "must be none, preset or a map"},
      {{"agent.type=kinematic", "agent.battery=preset"},
       "agent.battery: needs agent.type quadrotor"},
      {{"agent.battery={initial_charge: 0.0}"}, "agent.battery.initial_charge"},
      {{"agent.battery={soc: [0, 1], ocv: [3.3, .inf]}"}, "agent.battery.soc"},
      {{"agent.battery={resistance: .inf}"}, "agent.battery.resistance: must be a finite"},
      {{"agent.battery={cells: 4294967297}"}, "agent.battery.cells: must be from 1 to 24"},
      {{"agent.battery={capacity_mah: -5}"}, "agent.battery.capacity_mah: must be > 0, got -5"},
      {{"agent.vehicle={preset: crazyflie, k_h: .inf}"}, "agent.vehicle.k_h: must be a finite"},
  };
  for (const auto& [sets, message] : refused)
    EXPECT_NE(error_of(sets).find(message), std::string::npos)
        << sets.back() << ": " << error_of(sets);
  // The Battery itself refuses a table it cannot read.
  BatteryParams bad = crazyflie_battery();
  bad.ocv.pop_back();
  EXPECT_THROW(Battery{bad}, std::invalid_argument);
}

TEST(Battery, AnEmptyBatteryEndsTheSearchWithItsStatusAndEnergy) {
  register_quadrotor_agent();
  // 3% of the charge: about 10 s of flight.
  const World w = quad({"agent.battery={initial_charge: 0.03}", "stop.max_time=600"});
  const TrialResult r = run_trial(w, 3, TrialOptions{.full_logs = true});
  EXPECT_EQ(r.status, Status::BatteryDepleted) << r.failure;
  EXPECT_NE(r.failure.find("battery_depleted: "), std::string::npos) << r.failure;
  EXPECT_GT(r.time, 2.0);
  EXPECT_LT(r.time, 60.0);
  ASSERT_TRUE(r.vehicle.battery);
  // The energy the battery delivered is at least the rotor work over the efficiency.
  const BatteryParams b = crazyflie_battery();
  EXPECT_GE(r.vehicle.electrical_energy, r.vehicle.energy / b.efficiency);
  EXPECT_NEAR(r.vehicle.electrical_energy,
              r.vehicle.energy / b.efficiency + b.avionics_power * r.time, 1e-6);
  EXPECT_LT(r.vehicle.remaining_charge, 0.03);
  const auto j = summary_json(w, r);
  EXPECT_EQ(j["status"], "battery_depleted");
  EXPECT_NEAR(j["battery"]["energy_wh"].get<double>(), r.vehicle.electrical_energy / 3600, 1e-12);
  // Without a battery, the same seed flies the same path (the battery changes nothing
  // until it runs out).
  const TrialResult free =
      run_trial(quad({"stop.max_time=600"}), 3, TrialOptions{.full_logs = true});
  ASSERT_GE(free.trajectory.size(), r.trajectory.size());
  for (std::size_t i = 0; i + 1 < r.trajectory.size(); ++i)
    ASSERT_EQ(free.trajectory[i].p, r.trajectory[i].p) << i;
  EXPECT_FALSE(summary_json(quad({}), free).contains("battery"));
}

}  // namespace
}  // namespace levysim
