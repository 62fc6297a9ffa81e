# One step of a test series (/scenario/events, latched): what the scenario did and how it went.
uint8 START=0
uint8 DONE=1
uint8 SUMMARY=2
Header header           # stamp: ROS time of the event
uint32 series           # the report's test series, 1..3
uint32 step             # 1-based step of the series (0 for the summary)
uint8 kind              # START, DONE or SUMMARY
string what             # the step in words ("set_formation line", "drive turtle1 away", ...)
string agent            # the turtle the step drives ('' when none)
string service          # the service called for this step ('' when none)
string request          # that service request as YAML ('' when none)
bool ok                 # DONE: the step did what it should; SUMMARY: every step did
float64 duration        # DONE: seconds of ROS time the step took; SUMMARY: the whole series
string detail           # the figures the step was judged on, in words
