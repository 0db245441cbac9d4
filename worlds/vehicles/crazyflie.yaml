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
