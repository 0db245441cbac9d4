# The seed paper's first scenario: one dense cluster in the middle of the arena.
# Decisions (docs/model.md, section 3a): the arena is [-100, 100] m per axis so the stated
# entry [-100, 100] lies inside; the paper gives no cluster radius, we use 10 m.
name: paper_single_cluster
seed: 1
dimensions: 2
arena:
  min: [-100, -100]        # m
  max: [100, 100]          # m
  boundary: truncate       # a flight that meets a wall ends there; the next one starts
start: [-100, 100]         # the entry, a corner of the arena
rewards:
  clusters:
    - {center: [0, 0], radius: 10, count: 1000}   # uniform in the disc
search:
  policy: levy
  mu: 2.0                  # inverse-square Lévy walk
  detection_radius: 5      # r_d, m; min_flight defaults to it
  collect_radius: 0.5      # m
  foraging: destructive    # a reward is consumed on collection
  speed: 2.0               # m/s
agent:
  type: kinematic          # the exact point searcher
stop:
  max_time: 20000          # s
  when: all_collected
