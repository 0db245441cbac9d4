# Viswanathan et al. (Nature 1999), destructive foraging: as the non-destructive world,
# but every target is consumed when found. Theory: efficiency is largest as mu -> 1.
# lambda = 1 / (2 rho r_d) = 100 m at the start (the field thins as targets go).
name: viswanathan_destructive
seed: 1
dimensions: 2
arena: {min: [-500, -500], max: [500, 500], boundary: periodic}
start: [0, 0]
rewards: {poisson: {density: 0.005}}
search:
  policy: levy
  mu: 2.0
  min_flight: 1
  detection_radius: 1
  collect_radius: 0.1
  foraging: destructive
  speed: 1.0
stop:
  max_time: 200000         # a 2e5 m path: about 2000 of the 5000 targets
  max_flights: 100000000
  when: max_time
