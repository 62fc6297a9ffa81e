# base:=ideal (turtlesim): the controller's and the safety filter's caps, their own defaults
# (first_turn_then_move.control.DEFAULTS, formation_safety.defaults). Loaded into the
# first_turn_then_move and safety_filter namespaces by agent.launch, formation.launch and robot.launch.
max_linear: 0.5    # m/s
max_angular: 1.5   # rad/s
