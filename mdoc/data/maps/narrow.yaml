# Narrow (PF-yield): two 0.02-thick walls on x = 0 leave a 0.42-wide corridor at y = 0.
name: narrow
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.0, 0.605], size: [0.02, 0.79]}
  - {center: [0.0, -0.605], size: [0.02, 0.79]}
circles: []
start: [-0.8, 0.0]
goal: [0.8, 0.0]
