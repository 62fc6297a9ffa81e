#!/bin/bash
# Regenerates the recorded bags of the report's test series with the real nodes:
#   tools/record_series.sh [1 2 3]      (make bags)
# Each runs launch/seriesN.launch record:=true on a private master (a free port, which roslaunch
# starts and stops), writing rosbag_tests/bags/seriesN.bag and the formation node's parameters
# beside it (seriesN.bag.yaml). RTF (default 4) sets the real-time factor.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH=/usr/bin:/bin:$PATH
set +u; source devel/setup.bash; set -u
series=("$@"); ((${#series[@]})) || series=(1 2 3)
for s in "${series[@]}"; do
  bag=$PWD/rosbag_tests/bags/series$s.bag
  rm -f "$bag" "$bag.yaml" "$bag.active"
  port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  echo "== series $s -> $bag"
  ROS_MASTER_URI=http://127.0.0.1:$port roslaunch --disable-title launch/series$s.launch \
    record:=true bag:="$bag" real_time_factor:="${RTF:-4}" seed:="${SEED:-$s}" >"/tmp/record_series$s.log" 2>&1
  grep -E "series $s step|PASS|FAIL" "/tmp/record_series$s.log" | sed 's/^/   /'
  [ -f "$bag" ] || { echo "no bag written for series $s (log: /tmp/record_series$s.log)"; exit 1; }
  rosbag info "$bag" | grep -E "duration|size|messages"
done
