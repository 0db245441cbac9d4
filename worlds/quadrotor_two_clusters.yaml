# The seed paper's second scenario flown by a physics quadrotor: a Bullet rigid body with
# rotors, motor lag and drag, tracking each Lévy leg with a cascaded position/attitude
# controller. Every output of the idealized searcher is produced from the flown path.
name: quadrotor_two_clusters
seed: 1
dimensions: 2
arena:
  min: [-100, -100]        # m
  max: [100, 100]
  boundary: truncate
  altitude: 2.0            # m: 2D worlds are flown at this height
  ground_z: 0.0            # m: a ground plane; touching it faster than crash_speed crashes
start: [-100, 100]
rewards:
  clusters:
    - {center: [-50, -10], radius: 20, count: 500}
    - {center: [40, 50], radius: 10, count: 1000}
search:
  policy: levy
  mu: 2.0
  detection_radius: 10     # r_d, m
  collect_radius: 0.5      # m
  foraging: destructive
  speed: 2.0               # m/s, the cruise speed of every leg
agent:
  type: quadrotor
  vehicle: crazyflie       # a preset in worlds/vehicles/, or a map of fields
  physics_rate: 1000       # Hz: Bullet, motors, attitude loop
  control_rate: 500        # Hz: position loop
  log_rate: 50             # Hz: trajectory.csv rows
  acceleration: 2.0        # m/s^2 at the start and end of each leg
  yaw: hold                # hold | along (face the flight direction)
stop:
  max_time: 20000          # s
  when: all_collected
