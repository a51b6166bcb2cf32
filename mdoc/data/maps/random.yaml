# Random map of the paper: 5.0 % obstacle area raw, 13.7 % once inflated by R = 0.05.
name: random
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.7531, -0.5392], size: [0.15, 0.15]}
  - {center: [-0.3253, 0.1643], size: [0.15, 0.15]}
  - {center: [-0.1839, -0.5433], size: [0.15, 0.15]}
  - {center: [-0.7377, 0.4715], size: [0.15, 0.15]}
  - {center: [0.2648, 0.7227], size: [0.15, 0.15]}
circles:
  - {center: [0.0815, 0.1947], radius: 0.075}
  - {center: [0.0548, -0.1643], radius: 0.075}
  - {center: [0.7155, 0.5284], radius: 0.075}
  - {center: [-0.1084, 0.4687], radius: 0.075}
  - {center: [0.3384, -0.3974], radius: 0.075}
