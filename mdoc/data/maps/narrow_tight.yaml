# More-Constrained Narrow: 0.20-thick walls on x = 0 leave a 0.25-wide corridor at y = 0.
name: narrow_tight
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.0, 0.5625], size: [0.2, 0.875]}
  - {center: [0.0, -0.5625], size: [0.2, 0.875]}
circles: []
start: [-0.8, 0.0]
goal: [0.8, 0.0]
