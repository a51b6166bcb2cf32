# Four robots swap places across the empty map (the README's scenario example).
name: swap4
map: empty
radius: 0.05
robots:
  - {start: [-0.8, 0.0], goal: [0.8, 0.0]}
  - {start: [0.8, 0.0], goal: [-0.8, 0.0]}
  - {start: [0.0, -0.8], goal: [0.0, 0.8]}
  - {start: [0.0, 0.8], goal: [0.0, -0.8]}
dynamics: single_integrator
planner: {num_samples: 64, num_steps: 100, horizon: 64}
search: {time_limit: 120}
seed: 0
