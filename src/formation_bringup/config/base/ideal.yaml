# base:=ideal (turtlesim): the controller's and the safety filter's caps, their own defaults
# (first_turn_then_move.control.DEFAULTS, formation_safety.defaults).
# Not loaded (base:=ideal leaves the nodes' defaults, and any cap set beside the launch, alone);
# the other profiles' files are loaded into the first_turn_then_move and safety_filter namespaces
# by agent.launch, formation.launch and robot.launch. test_base_launch checks these are the defaults.
max_linear: 0.5    # m/s
max_angular: 1.5   # rad/s
