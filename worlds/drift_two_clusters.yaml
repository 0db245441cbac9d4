# The seed paper's second scenario in a steady wind with turbulence, flown by the
# quadrotor on air-relative navigation: a memoryless, GPS-denied robot dead-reckons from
# its airspeed, so every flight's ground track drifts downwind by wind x time. The
# summary's mean_drift_velocity measures that bias; flights.csv has each flight's
# commanded and realised ground displacement.
#
# Turbulence: MIL-F-8785C's "moderate" assumes 30 kt (15 m/s) of wind at 20 ft, which
# gives sigma_u = 3 m/s at 2 m altitude: beyond a 27 g Crazyflie and out of keeping
# with a 1.5 m/s mean wind. "light" (15 kt, sigma_u = 1.5 m/s here) is the realistic
# level for this vehicle. With wind.turbulence: moderate the seed-1 run ends lost_control
# after 2018 s: at its tilt limit it cannot settle within collect_radius of a reward.
name: drift_two_clusters
seed: 1
dimensions: 2
arena:
  min: [-100, -100]
  max: [100, 100]
  boundary: truncate
  altitude: 2.0
start: [-100, 100]
rewards:
  clusters:
    - {center: [-50, -10], radius: 20, count: 500}
    - {center: [40, 50], radius: 10, count: 1000}
search:
  policy: levy
  mu: 2.0
  detection_radius: 10
  collect_radius: 0.5
  speed: 2.0
agent:
  type: quadrotor
  vehicle: crazyflie
wind:
  mean_speed: 1.5          # m/s
  heading_deg: -45         # the air moves towards the south-east, away from the entry corner
  turbulence: light        # Dryden, low altitude (see the note above)
navigation:
  source: air_relative     # ground_truth | odometry | air_relative
stop:
  max_time: 20000
  when: all_collected
