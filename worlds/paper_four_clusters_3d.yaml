# The seed paper's third scenario: four clusters in a 3D configuration space with no
# ground (z spans [-100, 100] m). Entry at the centre of the arena.
name: paper_four_clusters_3d
seed: 1
dimensions: 3
arena:
  min: [-100, -100, -100]  # m
  max: [100, 100, 100]
  boundary: truncate
start: [0, 0, 0]
rewards:
  clusters:                # uniform in the ball
    - {center: [30, 30, 0], radius: 20, count: 500}
    - {center: [-20, -20, 0], radius: 10, count: 1000}
    - {center: [-50, -50, 30], radius: 35, count: 1500}
    - {center: [65, -65, 0], radius: 10, count: 500}
search:
  policy: levy
  mu: 2.0
  detection_radius: 10     # r_d, m
  collect_radius: 0.5
  foraging: destructive
  speed: 2.0               # m/s
agent:
  type: kinematic
stop:
  max_time: 50000          # s
  when: all_collected
