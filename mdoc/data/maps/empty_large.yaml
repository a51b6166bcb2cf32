name: empty_large
bounds: [-2.0, 2.0, -2.0, 2.0]
boxes: []
circles: []
