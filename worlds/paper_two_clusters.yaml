# The seed paper's second scenario: a wide sparse cluster and a small dense one.
# Arena [-100, 100] m per axis (docs/model.md, section 3a); entry at the corner [-100, 100].
name: paper_two_clusters
seed: 1
dimensions: 2
arena:
  min: [-100, -100]        # m
  max: [100, 100]
  boundary: truncate
start: [-100, 100]
rewards:
  clusters:
    - {center: [-50, -10], radius: 20, count: 500}    # uniform in the disc
    - {center: [40, 50], radius: 10, count: 1000}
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
  max_time: 20000          # s
  when: all_collected
