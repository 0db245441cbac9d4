# A terrain world (issue 16): a 200 m x 200 m valley between two hills, heights from
# hills_heights.csv (41 x 41 points, 5 m apart; the ground between them is piecewise
# linear). The hills hide rewards behind them; the searcher flies in 3D above the ground
# (the ceiling is 40 m). Rewards: a cluster in the valley floor and one over the saddle;
# draws below the ground are drawn again.
name: hills
seed: 1
dimensions: 3
arena:
  min: [-100, -100, 0]
  max: [100, 100, 40]
  boundary: truncate
start: [-75, 70, 8]
rewards:
  clusters:
    - {center: [60, -60, 6], radius: 12, count: 300}
    - {center: [0, -10, 12], radius: 10, count: 300}
obstacles:
  - {terrain: {file: hills_heights.csv, cell: 5, origin: [-100, -100]}}
search:
  policy: levy
  mu: 2.0
  detection_radius: 10
  collect_radius: 0.5
  foraging: destructive
  speed: 2.0
  line_of_sight: true      # the hills hide rewards
agent:
  type: kinematic
stop:
  max_time: 50000
  when: all_collected
