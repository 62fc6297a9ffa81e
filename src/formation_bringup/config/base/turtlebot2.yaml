# base:=turtlebot2 (Kobuki: 0.70 m/s, pi rad/s, headless_turtlesim.bases.PROFILES): the
# controller's own caps are inside the base's, so they stay as they are (ideal.yaml).
max_linear: 0.5    # m/s
max_angular: 1.5   # rad/s
