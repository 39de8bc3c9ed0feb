#!/usr/bin/env bash
# Maps a bag with launch/offline_mapping.launch and exits with its outcome, for scripts:
#   scripts/offline_mapping.sh BAG OUT_DIR [roslaunch args, e.g. use_odometry:=false]
# roslaunch exits 0 whenever its required bag_player ends, success or not (ROS 1 does not pass
# a required node's exit code on); bag_player's verdict is OUT_DIR/replay.json ("ok", "reason",
# removed at its start so never stale). Exit codes: 0 ok, 1 the replay failed (the reason on
# stderr), 2 bad usage. Needs the devel space's environment (source build/devel/setup.bash) and
# a free ROS master port (ROS_MASTER_URI, or roslaunch starts one).
set -uo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 BAG OUT_DIR [roslaunch args]" >&2
  exit 2
fi
bag=$(realpath -- "$1") || exit 2
out=$(realpath -m -- "$2")
shift 2
rm -f "$out/replay.json"
roslaunch sparse_nav offline_mapping.launch bag:="$bag" out:="$out" "$@"
rc=$?
if [[ ! -s $out/replay.json ]]; then
  echo "offline_mapping: no $out/replay.json (roslaunch exit $rc): the replay did not run" >&2
  exit 1
fi
if grep -q '"ok": true' "$out/replay.json"; then exit 0; fi
reason=$(sed -n 's/^ *"reason": "\(.*\)",\{0,1\}$/\1/p' "$out/replay.json")
echo "offline_mapping: failed: ${reason:-see $out/replay.json}" >&2
exit 1
