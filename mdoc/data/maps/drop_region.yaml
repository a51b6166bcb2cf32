# Drop-Region (Shaoul et al. 2025): four 0.4 x 0.4 blocks, one per quadrant.
name: drop_region
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes:
  - {center: [0.4, 0.4], size: [0.4, 0.4]}
  - {center: [-0.4, 0.4], size: [0.4, 0.4]}
  - {center: [0.4, -0.4], size: [0.4, 0.4]}
  - {center: [-0.4, -0.4], size: [0.4, 0.4]}
circles: []
