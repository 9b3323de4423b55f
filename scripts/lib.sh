# shellcheck shell=bash disable=SC2034  # root, build and py are the sourcing scripts'
# Sourced by the scripts (source "$(dirname "${BASH_SOURCE[0]}")/lib.sh") for what they must agree on:
#   root   the repository
#   build  the build folder, BUILD_DIR (default $root/build) made absolute: roslaunch starts the nodes in ~/.ros,
#          where a relative path would name nothing
#   py     Debian's python: catkin's, genmsg's and rosbag's modules are installed for it, not for a pyenv python3
#          earlier on PATH
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath -ms "${BUILD_DIR:-$root/build}")"
py=/usr/bin/python3

# build_targets TARGET...: scripts/build.sh of those targets into $build.
build_targets() {
  BUILD_DIR="$build" "$root/scripts/build.sh" "$@"
}

# roslaunch_private SECONDS LOG ARGS...: `roslaunch ARGS` in the build's devel space under a master of its own (a
# random port, so never another roscore of this machine), stopped with SIGINT after SECONDS, all output in LOG. Its
# exit status is ignored (the SIGINT ends every run): the callers read LOG.
roslaunch_private() {
  local seconds="$1" log="$2" port=$((11400 + RANDOM % 500))
  shift 2
  ROS_IP="${ROS_IP:-127.0.0.1}" ROS_MASTER_URI="http://127.0.0.1:$port" timeout -s INT "$seconds" \
    "$build/devel/env.sh" roslaunch -p "$port" "$@" >"$log" 2>&1 || true
}
