# Eight turtles on a sparse directed graph: turtle0 senses turtle1; every other turtle senses
# turtle0, and turtles 2, 4, 6 also sense 3, 5, 7 (11 edges of the 56 possible). turtle0 and
# turtle1 are globally reachable, so the octagon is reached from any start. The spectrum of
# D^-1 A is real ({1, -1, 0}), so goals do not spiral; h = 0.5 contracts the formation error by
# 1/2 per step (bench/convergence.py prints such figures; the report's 0.25 gives 0.75).
# The graph is not weight-balanced, so the formation does not keep the start's centroid: it
# settles around where turtle0 and turtle1 meet. From starts where those two are near a wall,
# slots can fall outside the world (the node then clamps those goals to the wall) and the
# octagon is not reached: seeds 2 and 3 do that, seeds 1, 4, 5, 6 do not (5 is in the tests).
#   roslaunch formation_stabilization square.launch seed:=5 config:=$(rospack find formation_stabilization)/config/eight.yaml
agents: [turtle0, turtle1, turtle2, turtle3, turtle4, turtle5, turtle6, turtle7]
adjacency:
  - [0, 1, 0, 0, 0, 0, 0, 0]
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [1, 0, 0, 1, 0, 0, 0, 0]
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [1, 0, 0, 0, 0, 1, 0, 0]
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [1, 0, 0, 0, 0, 0, 0, 1]
  - [1, 0, 0, 0, 0, 0, 0, 0]
formations:
  octagon: [[2.0, 0.0], [1.414, 1.414], [0.0, 2.0], [-1.414, 1.414], [-2.0, 0.0], [-1.414, -1.414], [-0.0, -2.0], [1.414, -1.414]]   # radius 2 m
formation: octagon
h: 0.5
# the arena [xmin, ymin, xmax, ymax], m: walls for the goals, the controllers and the safety filter
# (here turtlesim's world, 11.088889 m square: headless_turtlesim.kinematics.WORLD)
workspace: [0.0, 0.0, 11.088889, 11.088889]
