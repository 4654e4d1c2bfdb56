#!/usr/bin/env bash
# Run a command in the workspace's ROS 2 environment (scripts/setup.bash: the venv's Python first
# on PATH, the colcon overlay sourced, DDS discovery kept on this machine unless the caller chose
# a range on purpose). Usage: scripts/ros_env.sh COMMAND [ARGS...]
set -eo pipefail
# colcon's setup scripts read unset variables: sourced without -u.
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/setup.bash"
exec "$@"
