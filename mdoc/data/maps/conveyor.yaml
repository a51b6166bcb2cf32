# Conveyor (Shaoul et al. 2025): a short central bar between two longer bars.
name: conveyor
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.0, 0.0], size: [0.8, 0.1]}
  - {center: [0.0, 0.35], size: [1.0, 0.1]}
  - {center: [0.0, -0.35], size: [1.0, 0.1]}
circles: []
