environment:
  min: [0, 0]
  max: [5, 5]
  obstacles: []
robots:
  - type: double_integrator_0
    start: [1,2.5,0,0]
    goal: [4,2.5,0,0]
