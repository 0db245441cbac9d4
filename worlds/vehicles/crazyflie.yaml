# Crazyflie 2.x: mass, inertia, arm, kf as modelled in gym-pybullet-drones; km and the motor
# time constant from Foerster's system identification (ETH Zurich, 2015), see docs/model.md.
# Units: kg, m, s, rad/s. Rotor constants converted from per-rpm^2 by (60 / 2 pi)^2.
mass: 0.027                       # kg
inertia: [1.4e-5, 1.4e-5, 2.17e-5]  # principal moments, kg m^2
arm: 0.0397                       # centre to rotor, m
kf: 2.8815744627880866e-08          # thrust T = kf w^2, N/(rad/s)^2 (3.16e-10 N/rpm^2)
km: 1.7187300725171606e-10        # yaw torque Q = km w^2, N m/(rad/s)^2: 0.005964552 m x kf (Bitcraze firmware)
motor_time_constant: 0.072        # s: RotorPy's Crazyflie value, after Foerster 2015
rotor_speed_min: 0                # rad/s
rotor_speed_max: 2273.8547844853015   # rad/s: thrust-to-weight 2.25
drag: [3.0e-4, 3.0e-4, 6.0e-4]    # quadratic body drag, N/(m/s)^2; levysim's choice
collision_radius: 0.06            # m, for ground contact
rotor_drag: [9.1785e-7, 9.1785e-7, 10.311e-7]  # N/((rad/s)(m/s)): gym-pybullet-drones' DRAG_COEFF (times the sum of rotor speeds)
# Aerodynamics beyond rotor drag, as RotorPy's Crazyflie has them: none.
k_h: 0.0                          # translational lift, N/(m/s)^2
k_flap: 0.0                       # blade flapping, N m/((rad/s)(m/s))
motor_noise: 0.0                  # rotor-speed noise, rad/s (standard deviation)
imu:                              # Bosch BMI088 datasheet (the Crazyflie 2.1's IMU)
  name: bmi088
  rate: 500                       # Hz
  gyro_noise: 2.443460952792061e-04    # rad/s/sqrt(Hz): 0.014 deg/s/sqrt(Hz)
  gyro_bias_walk: 1.6160456036984533e-07  # rad/s/sqrt(s): reaches the 2 deg/h bias stability in an hour
  accel_noise: 1.71616375e-03          # m/s^2/sqrt(Hz): 175 ug/sqrt(Hz)
  accel_bias_walk: 6.537766666666667e-06  # m/s^2/sqrt(s): 40 ug in an hour (assumed)
battery:                          # the stock 250 mAh 1S LiPo (docs/model.md, "The battery")
  name: crazyflie_250mah_1s
  capacity_mah: 250
  cells: 1
  soc: [0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  ocv: [3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20]  # V per cell at rest
  resistance: 0.15                # ohm (assumed)
  cutoff: 3.0                     # V per cell: the firmware's critical-low voltage
  efficiency: 0.452               # shaft / electrical power: fit to Bitcraze's thrust-stand table
  avionics_power: 2.07            # W: the same fit's constant part
  initial_charge: 1.0
