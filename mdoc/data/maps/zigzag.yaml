# Zigzag: two walls from opposite sides; from the middle lane to the top the way first leads away.
name: zigzag
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [-0.3, -0.3], size: [1.4, 0.1]}
  - {center: [0.3, 0.3], size: [1.4, 0.1]}
circles: []
start: [0.6, 0.0]
goal: [0.6, 0.7]
