name: huge
dimensions: 3
arena: {min: [0, 0, 0], max: [1e6, 1e6, 1e6]}
rewards:
  clusters:
    - {center: [5e5, 5e5, 5e5], radius: 1e5, count: 1000000000}
    - {center: [5e5, 5e5, 5e5], radius: 1e5, count: 1000000000}
  poisson: {density: 1e300}
