# A team of four memoryless Lévy searchers on the seed paper's second scenario: the same
# arena, clusters and search as paper_two_clusters.yaml, one member entering at each
# corner. The members share the reward field: a reward one collects is gone for all
# (docs/model.md, section 9a). README, "Teams".
name: team_two_clusters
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
team:
  size: 4
  starts: [[-100, 100], [100, 100], [100, -100], [-100, -100]]   # m, one per member
  # spread: 5.0            # instead of starts: each member within 5 m of `start`
  # members: [{}, {search: {mu: 1.5}}]   # a member's own search keys over the world's
stop:
  max_time: 20000          # s
  when: all_collected
