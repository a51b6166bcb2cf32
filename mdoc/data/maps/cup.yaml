# Cup: a U open to the left; from inside it the goal on the right lies behind its bottom.
name: cup
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.3, 0.0], size: [0.1, 1.1]}
  - {center: [-0.05, 0.5], size: [0.8, 0.1]}
  - {center: [-0.05, -0.5], size: [0.8, 0.1]}
circles: []
start: [0.0, 0.0]
goal: [0.7, 0.0]
