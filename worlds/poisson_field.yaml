# A uniform random field for theory runs (docs/model.md, sections 6 and 12): a periodic arena, so
# walls do not bias the search, and non-destructive foraging as in Viswanathan et al.
# Mean free path lambda = 1 / (2 rho r_d) = 1 / (2 * 1e-3 * 1) = 500 m; lambda/r_d = 500.
name: poisson_field
seed: 1
dimensions: 2
arena:
  min: [-500, -500]
  max: [500, 500]
  boundary: periodic       # a searcher leaving one edge enters at the opposite one
start: [0, 0]
rewards:
  poisson: {density: 1.0e-3}   # rewards per m^2: 1000 in the arena
search:
  policy: levy
  mu: 2.0
  min_flight: 1            # m (= r_d)
  max_flight: .inf         # unbounded: flights wrap around the torus
  detection_radius: 1
  collect_radius: 0.5
  restart_distance: 1      # r_o: a visited reward is hidden until the searcher is this far
  foraging: non_destructive
  speed: 1.0
stop:
  max_time: 200000         # s
  when: max_time
