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
