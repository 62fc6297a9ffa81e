# Two turtles 3 m apart on a horizontal line that swap places: head-on, the symmetric deadlock
# case of a barrier filter (test/safety.test). Complete graph (weight 1 each way).
agents: [turtle0, turtle1]
adjacency:
  - [0.0, 1.0]
  - [1.0, 0.0]
formations:
  pair: [[0, 0], [3, 0]]
  swap: [[3, 0], [0, 0]]
formation: pair
h: 0.25
theta: 0.0
rate: 10.0
reached_tolerance: 0.1
stale_timeout: 2.0
# the arena [xmin, ymin, xmax, ymax], m: walls for the goals, the controllers and the safety filter
# (here turtlesim's world, 11.088889 m square: headless_turtlesim.kinematics.WORLD)
workspace: [0.0, 0.0, 11.088889, 11.088889]
