name: empty_xlarge
bounds: [-3.0, 3.0, -3.0, 3.0]
boxes: []
circles: []
