# A town grid (issue 16's urban search): 8 x 8 blocks on a 48 m pitch, 256 buildings.
# Each block is four 15 m x 15 m buildings around a courtyard where two 6 m alleys cross;
# 12 m streets run between blocks (x and y = 0, +-48, +-96, ...). Heights are ignored in
# 2D: the searcher sees footprints. Rewards: three clusters, in a courtyard, at a street
# crossing and along a street; they are drawn outside the buildings.
name: urban_blocks
seed: 1
dimensions: 2
arena:
  min: [-192, -192]
  max: [192, 192]
  boundary: truncate
start: [0, 0]                # a street crossing
rewards:
  clusters:
    - {center: [72, 72], radius: 12, count: 200}      # a courtyard and its alleys
    - {center: [-96, 48], radius: 15, count: 300}     # a street crossing
    - {center: [-24, -144], radius: 20, count: 200}   # a courtyard, spilling into streets
obstacles:
  - {box: {center: [-178.5, -178.5], size: [15, 15]}}
  - {box: {center: [-178.5, -157.5], size: [15, 15]}}
  - {box: {center: [-157.5, -178.5], size: [15, 15]}}
  - {box: {center: [-157.5, -157.5], size: [15, 15]}}
  - {box: {center: [-178.5, -130.5], size: [15, 15]}}
  - {box: {center: [-178.5, -109.5], size: [15, 15]}}
  - {box: {center: [-157.5, -130.5], size: [15, 15]}}
  - {box: {center: [-157.5, -109.5], size: [15, 15]}}
  - {box: {center: [-178.5, -82.5], size: [15, 15]}}
  - {box: {center: [-178.5, -61.5], size: [15, 15]}}
  - {box: {center: [-157.5, -82.5], size: [15, 15]}}
  - {box: {center: [-157.5, -61.5], size: [15, 15]}}
  - {box: {center: [-178.5, -34.5], size: [15, 15]}}
  - {box: {center: [-178.5, -13.5], size: [15, 15]}}
  - {box: {center: [-157.5, -34.5], size: [15, 15]}}
  - {box: {center: [-157.5, -13.5], size: [15, 15]}}
  - {box: {center: [-178.5, 13.5], size: [15, 15]}}
  - {box: {center: [-178.5, 34.5], size: [15, 15]}}
  - {box: {center: [-157.5, 13.5], size: [15, 15]}}
  - {box: {center: [-157.5, 34.5], size: [15, 15]}}
  - {box: {center: [-178.5, 61.5], size: [15, 15]}}
  - {box: {center: [-178.5, 82.5], size: [15, 15]}}
  - {box: {center: [-157.5, 61.5], size: [15, 15]}}
  - {box: {center: [-157.5, 82.5], size: [15, 15]}}
  - {box: {center: [-178.5, 109.5], size: [15, 15]}}
  - {box: {center: [-178.5, 130.5], size: [15, 15]}}
  - {box: {center: [-157.5, 109.5], size: [15, 15]}}
  - {box: {center: [-157.5, 130.5], size: [15, 15]}}
  - {box: {center: [-178.5, 157.5], size: [15, 15]}}
  - {box: {center: [-178.5, 178.5], size: [15, 15]}}
  - {box: {center: [-157.5, 157.5], size: [15, 15]}}
  - {box: {center: [-157.5, 178.5], size: [15, 15]}}
  - {box: {center: [-130.5, -178.5], size: [15, 15]}}
  - {box: {center: [-130.5, -157.5], size: [15, 15]}}
  - {box: {center: [-109.5, -178.5], size: [15, 15]}}
  - {box: {center: [-109.5, -157.5], size: [15, 15]}}
  - {box: {center: [-130.5, -130.5], size: [15, 15]}}
  - {box: {center: [-130.5, -109.5], size: [15, 15]}}
  - {box: {center: [-109.5, -130.5], size: [15, 15]}}
  - {box: {center: [-109.5, -109.5], size: [15, 15]}}
  - {box: {center: [-130.5, -82.5], size: [15, 15]}}
  - {box: {center: [-130.5, -61.5], size: [15, 15]}}
  - {box: {center: [-109.5, -82.5], size: [15, 15]}}
  - {box: {center: [-109.5, -61.5], size: [15, 15]}}
  - {box: {center: [-130.5, -34.5], size: [15, 15]}}
  - {box: {center: [-130.5, -13.5], size: [15, 15]}}
  - {box: {center: [-109.5, -34.5], size: [15, 15]}}
  - {box: {center: [-109.5, -13.5], size: [15, 15]}}
  - {box: {center: [-130.5, 13.5], size: [15, 15]}}
  - {box: {center: [-130.5, 34.5], size: [15, 15]}}
  - {box: {center: [-109.5, 13.5], size: [15, 15]}}
  - {box: {center: [-109.5, 34.5], size: [15, 15]}}
  - {box: {center: [-130.5, 61.5], size: [15, 15]}}
  - {box: {center: [-130.5, 82.5], size: [15, 15]}}
  - {box: {center: [-109.5, 61.5], size: [15, 15]}}
  - {box: {center: [-109.5, 82.5], size: [15, 15]}}
  - {box: {center: [-130.5, 109.5], size: [15, 15]}}
  - {box: {center: [-130.5, 130.5], size: [15, 15]}}
  - {box: {center: [-109.5, 109.5], size: [15, 15]}}
  - {box: {center: [-109.5, 130.5], size: [15, 15]}}
  - {box: {center: [-130.5, 157.5], size: [15, 15]}}
  - {box: {center: [-130.5, 178.5], size: [15, 15]}}
  - {box: {center: [-109.5, 157.5], size: [15, 15]}}
  - {box: {center: [-109.5, 178.5], size: [15, 15]}}
  - {box: {center: [-82.5, -178.5], size: [15, 15]}}
  - {box: {center: [-82.5, -157.5], size: [15, 15]}}
  - {box: {center: [-61.5, -178.5], size: [15, 15]}}
  - {box: {center: [-61.5, -157.5], size: [15, 15]}}
  - {box: {center: [-82.5, -130.5], size: [15, 15]}}
  - {box: {center: [-82.5, -109.5], size: [15, 15]}}
  - {box: {center: [-61.5, -130.5], size: [15, 15]}}
  - {box: {center: [-61.5, -109.5], size: [15, 15]}}
  - {box: {center: [-82.5, -82.5], size: [15, 15]}}
  - {box: {center: [-82.5, -61.5], size: [15, 15]}}
  - {box: {center: [-61.5, -82.5], size: [15, 15]}}
  - {box: {center: [-61.5, -61.5], size: [15, 15]}}
  - {box: {center: [-82.5, -34.5], size: [15, 15]}}
  - {box: {center: [-82.5, -13.5], size: [15, 15]}}
  - {box: {center: [-61.5, -34.5], size: [15, 15]}}
  - {box: {center: [-61.5, -13.5], size: [15, 15]}}
  - {box: {center: [-82.5, 13.5], size: [15, 15]}}
  - {box: {center: [-82.5, 34.5], size: [15, 15]}}
  - {box: {center: [-61.5, 13.5], size: [15, 15]}}
  - {box: {center: [-61.5, 34.5], size: [15, 15]}}
  - {box: {center: [-82.5, 61.5], size: [15, 15]}}
  - {box: {center: [-82.5, 82.5], size: [15, 15]}}
  - {box: {center: [-61.5, 61.5], size: [15, 15]}}
  - {box: {center: [-61.5, 82.5], size: [15, 15]}}
  - {box: {center: [-82.5, 109.5], size: [15, 15]}}
  - {box: {center: [-82.5, 130.5], size: [15, 15]}}
  - {box: {center: [-61.5, 109.5], size: [15, 15]}}
  - {box: {center: [-61.5, 130.5], size: [15, 15]}}
  - {box: {center: [-82.5, 157.5], size: [15, 15]}}
  - {box: {center: [-82.5, 178.5], size: [15, 15]}}
  - {box: {center: [-61.5, 157.5], size: [15, 15]}}
  - {box: {center: [-61.5, 178.5], size: [15, 15]}}
  - {box: {center: [-34.5, -178.5], size: [15, 15]}}
  - {box: {center: [-34.5, -157.5], size: [15, 15]}}
  - {box: {center: [-13.5, -178.5], size: [15, 15]}}
  - {box: {center: [-13.5, -157.5], size: [15, 15]}}
  - {box: {center: [-34.5, -130.5], size: [15, 15]}}
  - {box: {center: [-34.5, -109.5], size: [15, 15]}}
  - {box: {center: [-13.5, -130.5], size: [15, 15]}}
  - {box: {center: [-13.5, -109.5], size: [15, 15]}}
  - {box: {center: [-34.5, -82.5], size: [15, 15]}}
  - {box: {center: [-34.5, -61.5], size: [15, 15]}}
  - {box: {center: [-13.5, -82.5], size: [15, 15]}}
  - {box: {center: [-13.5, -61.5], size: [15, 15]}}
  - {box: {center: [-34.5, -34.5], size: [15, 15]}}
  - {box: {center: [-34.5, -13.5], size: [15, 15]}}
  - {box: {center: [-13.5, -34.5], size: [15, 15]}}
  - {box: {center: [-13.5, -13.5], size: [15, 15]}}
  - {box: {center: [-34.5, 13.5], size: [15, 15]}}
  - {box: {center: [-34.5, 34.5], size: [15, 15]}}
  - {box: {center: [-13.5, 13.5], size: [15, 15]}}
  - {box: {center: [-13.5, 34.5], size: [15, 15]}}
  - {box: {center: [-34.5, 61.5], size: [15, 15]}}
  - {box: {center: [-34.5, 82.5], size: [15, 15]}}
  - {box: {center: [-13.5, 61.5], size: [15, 15]}}
  - {box: {center: [-13.5, 82.5], size: [15, 15]}}
  - {box: {center: [-34.5, 109.5], size: [15, 15]}}
  - {box: {center: [-34.5, 130.5], size: [15, 15]}}
  - {box: {center: [-13.5, 109.5], size: [15, 15]}}
  - {box: {center: [-13.5, 130.5], size: [15, 15]}}
  - {box: {center: [-34.5, 157.5], size: [15, 15]}}
  - {box: {center: [-34.5, 178.5], size: [15, 15]}}
  - {box: {center: [-13.5, 157.5], size: [15, 15]}}
  - {box: {center: [-13.5, 178.5], size: [15, 15]}}
  - {box: {center: [13.5, -178.5], size: [15, 15]}}
  - {box: {center: [13.5, -157.5], size: [15, 15]}}
  - {box: {center: [34.5, -178.5], size: [15, 15]}}
  - {box: {center: [34.5, -157.5], size: [15, 15]}}
  - {box: {center: [13.5, -130.5], size: [15, 15]}}
  - {box: {center: [13.5, -109.5], size: [15, 15]}}
  - {box: {center: [34.5, -130.5], size: [15, 15]}}
  - {box: {center: [34.5, -109.5], size: [15, 15]}}
  - {box: {center: [13.5, -82.5], size: [15, 15]}}
  - {box: {center: [13.5, -61.5], size: [15, 15]}}
  - {box: {center: [34.5, -82.5], size: [15, 15]}}
  - {box: {center: [34.5, -61.5], size: [15, 15]}}
  - {box: {center: [13.5, -34.5], size: [15, 15]}}
  - {box: {center: [13.5, -13.5], size: [15, 15]}}
  - {box: {center: [34.5, -34.5], size: [15, 15]}}
  - {box: {center: [34.5, -13.5], size: [15, 15]}}
  - {box: {center: [13.5, 13.5], size: [15, 15]}}
  - {box: {center: [13.5, 34.5], size: [15, 15]}}
  - {box: {center: [34.5, 13.5], size: [15, 15]}}
  - {box: {center: [34.5, 34.5], size: [15, 15]}}
  - {box: {center: [13.5, 61.5], size: [15, 15]}}
  - {box: {center: [13.5, 82.5], size: [15, 15]}}
  - {box: {center: [34.5, 61.5], size: [15, 15]}}
  - {box: {center: [34.5, 82.5], size: [15, 15]}}
  - {box: {center: [13.5, 109.5], size: [15, 15]}}
  - {box: {center: [13.5, 130.5], size: [15, 15]}}
  - {box: {center: [34.5, 109.5], size: [15, 15]}}
  - {box: {center: [34.5, 130.5], size: [15, 15]}}
  - {box: {center: [13.5, 157.5], size: [15, 15]}}
  - {box: {center: [13.5, 178.5], size: [15, 15]}}
  - {box: {center: [34.5, 157.5], size: [15, 15]}}
  - {box: {center: [34.5, 178.5], size: [15, 15]}}
  - {box: {center: [61.5, -178.5], size: [15, 15]}}
  - {box: {center: [61.5, -157.5], size: [15, 15]}}
  - {box: {center: [82.5, -178.5], size: [15, 15]}}
  - {box: {center: [82.5, -157.5], size: [15, 15]}}
  - {box: {center: [61.5, -130.5], size: [15, 15]}}
  - {box: {center: [61.5, -109.5], size: [15, 15]}}
  - {box: {center: [82.5, -130.5], size: [15, 15]}}
  - {box: {center: [82.5, -109.5], size: [15, 15]}}
  - {box: {center: [61.5, -82.5], size: [15, 15]}}
  - {box: {center: [61.5, -61.5], size: [15, 15]}}
  - {box: {center: [82.5, -82.5], size: [15, 15]}}
  - {box: {center: [82.5, -61.5], size: [15, 15]}}
  - {box: {center: [61.5, -34.5], size: [15, 15]}}
  - {box: {center: [61.5, -13.5], size: [15, 15]}}
  - {box: {center: [82.5, -34.5], size: [15, 15]}}
  - {box: {center: [82.5, -13.5], size: [15, 15]}}
  - {box: {center: [61.5, 13.5], size: [15, 15]}}
  - {box: {center: [61.5, 34.5], size: [15, 15]}}
  - {box: {center: [82.5, 13.5], size: [15, 15]}}
  - {box: {center: [82.5, 34.5], size: [15, 15]}}
  - {box: {center: [61.5, 61.5], size: [15, 15]}}
  - {box: {center: [61.5, 82.5], size: [15, 15]}}
  - {box: {center: [82.5, 61.5], size: [15, 15]}}
  - {box: {center: [82.5, 82.5], size: [15, 15]}}
  - {box: {center: [61.5, 109.5], size: [15, 15]}}
  - {box: {center: [61.5, 130.5], size: [15, 15]}}
  - {box: {center: [82.5, 109.5], size: [15, 15]}}
  - {box: {center: [82.5, 130.5], size: [15, 15]}}
  - {box: {center: [61.5, 157.5], size: [15, 15]}}
  - {box: {center: [61.5, 178.5], size: [15, 15]}}
  - {box: {center: [82.5, 157.5], size: [15, 15]}}
  - {box: {center: [82.5, 178.5], size: [15, 15]}}
  - {box: {center: [109.5, -178.5], size: [15, 15]}}
  - {box: {center: [109.5, -157.5], size: [15, 15]}}
  - {box: {center: [130.5, -178.5], size: [15, 15]}}
  - {box: {center: [130.5, -157.5], size: [15, 15]}}
  - {box: {center: [109.5, -130.5], size: [15, 15]}}
  - {box: {center: [109.5, -109.5], size: [15, 15]}}
  - {box: {center: [130.5, -130.5], size: [15, 15]}}
  - {box: {center: [130.5, -109.5], size: [15, 15]}}
  - {box: {center: [109.5, -82.5], size: [15, 15]}}
  - {box: {center: [109.5, -61.5], size: [15, 15]}}
  - {box: {center: [130.5, -82.5], size: [15, 15]}}
  - {box: {center: [130.5, -61.5], size: [15, 15]}}
  - {box: {center: [109.5, -34.5], size: [15, 15]}}
  - {box: {center: [109.5, -13.5], size: [15, 15]}}
  - {box: {center: [130.5, -34.5], size: [15, 15]}}
  - {box: {center: [130.5, -13.5], size: [15, 15]}}
  - {box: {center: [109.5, 13.5], size: [15, 15]}}
  - {box: {center: [109.5, 34.5], size: [15, 15]}}
  - {box: {center: [130.5, 13.5], size: [15, 15]}}
  - {box: {center: [130.5, 34.5], size: [15, 15]}}
  - {box: {center: [109.5, 61.5], size: [15, 15]}}
  - {box: {center: [109.5, 82.5], size: [15, 15]}}
  - {box: {center: [130.5, 61.5], size: [15, 15]}}
  - {box: {center: [130.5, 82.5], size: [15, 15]}}
  - {box: {center: [109.5, 109.5], size: [15, 15]}}
  - {box: {center: [109.5, 130.5], size: [15, 15]}}
  - {box: {center: [130.5, 109.5], size: [15, 15]}}
  - {box: {center: [130.5, 130.5], size: [15, 15]}}
  - {box: {center: [109.5, 157.5], size: [15, 15]}}
  - {box: {center: [109.5, 178.5], size: [15, 15]}}
  - {box: {center: [130.5, 157.5], size: [15, 15]}}
  - {box: {center: [130.5, 178.5], size: [15, 15]}}
  - {box: {center: [157.5, -178.5], size: [15, 15]}}
  - {box: {center: [157.5, -157.5], size: [15, 15]}}
  - {box: {center: [178.5, -178.5], size: [15, 15]}}
  - {box: {center: [178.5, -157.5], size: [15, 15]}}
  - {box: {center: [157.5, -130.5], size: [15, 15]}}
  - {box: {center: [157.5, -109.5], size: [15, 15]}}
  - {box: {center: [178.5, -130.5], size: [15, 15]}}
  - {box: {center: [178.5, -109.5], size: [15, 15]}}
  - {box: {center: [157.5, -82.5], size: [15, 15]}}
  - {box: {center: [157.5, -61.5], size: [15, 15]}}
  - {box: {center: [178.5, -82.5], size: [15, 15]}}
  - {box: {center: [178.5, -61.5], size: [15, 15]}}
  - {box: {center: [157.5, -34.5], size: [15, 15]}}
  - {box: {center: [157.5, -13.5], size: [15, 15]}}
  - {box: {center: [178.5, -34.5], size: [15, 15]}}
  - {box: {center: [178.5, -13.5], size: [15, 15]}}
  - {box: {center: [157.5, 13.5], size: [15, 15]}}
  - {box: {center: [157.5, 34.5], size: [15, 15]}}
  - {box: {center: [178.5, 13.5], size: [15, 15]}}
  - {box: {center: [178.5, 34.5], size: [15, 15]}}
  - {box: {center: [157.5, 61.5], size: [15, 15]}}
  - {box: {center: [157.5, 82.5], size: [15, 15]}}
  - {box: {center: [178.5, 61.5], size: [15, 15]}}
  - {box: {center: [178.5, 82.5], size: [15, 15]}}
  - {box: {center: [157.5, 109.5], size: [15, 15]}}
  - {box: {center: [157.5, 130.5], size: [15, 15]}}
  - {box: {center: [178.5, 109.5], size: [15, 15]}}
  - {box: {center: [178.5, 130.5], size: [15, 15]}}
  - {box: {center: [157.5, 157.5], size: [15, 15]}}
  - {box: {center: [157.5, 178.5], size: [15, 15]}}
  - {box: {center: [178.5, 157.5], size: [15, 15]}}
  - {box: {center: [178.5, 178.5], size: [15, 15]}}
search:
  policy: levy
  mu: 2.0
  detection_radius: 10
  collect_radius: 0.5
  foraging: destructive
  speed: 2.0
  line_of_sight: true         # the default with obstacles: walls hide rewards
agent:
  type: kinematic
stop:
  max_time: 50000
  when: all_collected
