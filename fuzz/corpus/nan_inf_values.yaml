name: nan
dimensions: 2
arena: {min: [.nan, 0], max: [.inf, -.inf]}
search: {mu: .nan, detection_radius: .inf, speed: -.inf, max_flight: .nan}
rewards:
  clusters:
    - {center: [1e308, -1e308], radius: 1e-320, count: 9223372036854775807}
stop: {max_time: .inf, max_flights: -1}
