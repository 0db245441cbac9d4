# Viswanathan et al. (Nature 1999), non-destructive foraging: a uniform random field in a
# periodic arena (walls do not matter), the flight cut on detection, the searcher goes to
# the target, and the next flight starts there, blind to it until r_o away.
# lambda = 1 / (2 rho r_d) = 1 / (2 * 0.005 * 1) = 100 m: lambda / r_d = 100.
# Efficiency eta = visits / distance; lambda * eta is the dimensionless form.
# A sweep over mu (README, Sweeps): levysim sweep worlds/viswanathan_nondestructive.yaml
#   --grid search.mu=1.1:3.0:0.1 --trials 20
name: viswanathan_nondestructive
seed: 1
dimensions: 2
arena: {min: [-500, -500], max: [500, 500], boundary: periodic}
start: [0, 0]
rewards: {poisson: {density: 0.005}}   # 5000 rewards
search:
  policy: levy
  mu: 2.0
  min_flight: 1            # = r_d
  detection_radius: 1
  collect_radius: 0.1
  restart_distance: 1      # r_o = r_d
  foraging: non_destructive
  speed: 1.0               # time is distance
stop:
  max_time: 2000000        # a 2e6 m path per trial
  max_flights: 100000000
  when: max_time
