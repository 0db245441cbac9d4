name: [list, not, name]
dimensions: three
seed: -1
search: [1, 2]
wind: {mean: [1, 2, 3, 4], turbulence: hurricane}
vehicle: {preset: crazyflie, mass: "heavy", inertia: [1, 2]}
agent: quadrotor
? [complex, key]
: value
