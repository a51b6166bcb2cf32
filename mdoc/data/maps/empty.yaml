name: empty
bounds: [-1.0, 1.0, -1.0, 1.0]
boxes: []
circles: []
