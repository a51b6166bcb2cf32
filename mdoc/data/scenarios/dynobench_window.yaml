# A db-CBS / dynobench instance: two double integrators pass through a window.
environment:
  min: [-1.5, -0.75]
  max: [1.5, 0.75]
  obstacles:
    - {type: box, center: [0.0, 0.5], size: [0.2, 0.5]}
    - {type: box, center: [0.0, -0.5], size: [0.2, 0.5]}
robots:
  - {type: double_integrator_0, start: [-1.0, 0.3, 0.0, 0.0], goal: [1.0, -0.3, 0.0, 0.0]}
  - {type: double_integrator_0, start: [-1.0, -0.3, 0.0, 0.0], goal: [1.0, 0.3, 0.0, 0.0]}
