# The paper's ConveyorBoundary instance with six robots.
name: conveyor_weave
map: conveyor
setup: {type: weave, robots: 6}
dynamics: single_integrator
search: {time_limit: 300}
