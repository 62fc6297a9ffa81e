# The report's configuration (Liu 2016, section 4.1): four agents on the complete graph with
# equal weights 1/3 (so D_out = I_4), h = 0.25, and the two formations Z1 (square) and Z2 (line).
# Loaded into the formation_stabilization node's private namespace.
agents: [turtle0, turtle1, turtle2, turtle3]
adjacency:
  - [0.0, 0.3333333333333333, 0.3333333333333333, 0.3333333333333333]
  - [0.3333333333333333, 0.0, 0.3333333333333333, 0.3333333333333333]
  - [0.3333333333333333, 0.3333333333333333, 0.0, 0.3333333333333333]
  - [0.3333333333333333, 0.3333333333333333, 0.3333333333333333, 0.0]
formations:
  square: [[0, 0], [0, 3], [3, 3], [3, 0]]   # Z1
  line: [[0, 0], [1, 1], [2, 2], [3, 3]]     # Z2
formation: square
h: 0.25
theta: 0.0
rate: 10.0
reached_tolerance: 0.1
stale_timeout: 2.0
# the arena [xmin, ymin, xmax, ymax], m: walls for the goals, the controllers and the safety filter
# (here turtlesim's world, 11.088889 m square: headless_turtlesim.kinematics.WORLD)
workspace: [0.0, 0.0, 11.088889, 11.088889]
