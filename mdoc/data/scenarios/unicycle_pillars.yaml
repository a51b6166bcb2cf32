# Three unicycles around inline obstacles: two boxes and a circle, with headings in the starts.
name: unicycle_pillars
map:
  name: pillars
  bounds: [-1, 1, -1, 1]
  boxes:
    - {center: [0.0, 0.45], size: [0.3, 0.3]}
    - {center: [0.0, -0.45], size: [0.3, 0.3]}
  circles:
    - {center: [0.0, 0.0], radius: 0.1}
robots:
  - {start: [-0.8, 0.4, 0.0], goal: [0.8, 0.4]}      # x [m], y [m], heading [rad]
  - {start: [-0.8, -0.4, 0.0], goal: [0.8, -0.4]}
  - {start: [0.8, 0.0, 3.14159], goal: [-0.8, 0.0]}
dynamics: {name: unicycle, params: {dt: 0.078125}}
planner: {num_samples: 64, num_steps: 100}
goal_tolerance: 0.08
search: {time_limit: 300}
