# Hummingbird-class 0.5 kg quadrotor, as modelled in RotorPy (docs/model.md, section 7).
# Units: kg, m, s, rad/s.
mass: 0.5                          # kg
inertia: [3.65e-3, 3.68e-3, 7.03e-3]  # principal moments, kg m^2
arm: 0.17                          # centre to rotor, m
kf: 5.57e-6                        # thrust T = kf w^2, N/(rad/s)^2
km: 1.36e-7                        # yaw torque Q = km w^2, N m/(rad/s)^2
motor_time_constant: 0.005         # s
rotor_speed_min: 0                 # rad/s
rotor_speed_max: 1500              # rad/s
drag: [5.0e-3, 5.0e-3, 1.0e-2]     # parasitic drag coefficients, N/(m/s)^2
collision_radius: 0.22             # m, for ground contact
rotor_drag: [1.19e-4, 1.19e-4, 2.32e-4]  # N/((rad/s)(m/s)): RotorPy's rotor drag k_d (in plane) and induced inflow k_z
k_h: 0.0                           # translational lift, N/(m/s)^2: RotorPy's Hummingbird has none
k_flap: 0.0                        # blade flapping, N m/((rad/s)(m/s)): RotorPy's 0
motor_noise: 0.0                   # rotor-speed noise, rad/s (RotorPy's Hummingbird: 50)
imu:                               # InvenSense MPU-6000 datasheet (Pixhawk-class autopilots)
  name: mpu6000
  rate: 500                        # Hz
  gyro_noise: 8.726646259971648e-05    # rad/s/sqrt(Hz): 0.005 deg/s/sqrt(Hz)
  gyro_bias_walk: 1.6160456036984532e-06  # rad/s/sqrt(s): 20 deg/h in an hour (assumed)
  accel_noise: 3.9226600000000006e-03            # m/s^2/sqrt(Hz): 400 ug/sqrt(Hz)
  accel_bias_walk: 1.634441666666667e-05  # m/s^2/sqrt(s): 100 ug in an hour (assumed)
battery:                           # a 2100 mAh 3S LiPo, as AscTec's Hummingbird flies
  name: lipo_2100mah_3s
  capacity_mah: 2100
  cells: 3
  soc: [0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  ocv: [3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20]  # V per cell at rest
  resistance: 0.06                 # ohm (assumed)
  cutoff: 3.3                      # V per cell
  efficiency: 0.75                 # shaft / electrical power (assumed, brushless)
  avionics_power: 5.0              # W (assumed)
  initial_charge: 1.0
