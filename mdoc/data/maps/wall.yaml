# Wall: one 0.2 x 1.4 wall across the middle; the straight line from left to right runs into it.
name: wall
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.0, 0.0], size: [0.2, 1.4]}
circles: []
start: [-0.6, 0.0]
goal: [0.6, 0.0]
