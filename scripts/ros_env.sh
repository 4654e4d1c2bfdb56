#!/usr/bin/env bash
# Run a command in the workspace's ROS 2 environment (scripts/setup.bash: the venv's Python first
# on PATH, the colcon overlay sourced, DDS discovery kept on this machine unless the caller chose
# a range on purpose). Usage: scripts/ros_env.sh COMMAND [ARGS...]
set -eo pipefail
if [[ $# -eq 0 || "$1" == -h || "$1" == --help ]]; then
  # Asked for: on stdout, exit 0; no command at all: a usage error, on stderr, exit 2.
  [[ $# -gt 0 ]] || exec >&2
  cat <<'EOF'
usage: scripts/ros_env.sh COMMAND [ARGS...]

Runs COMMAND in the workspace's ROS 2 environment: the venv's Python first on PATH, the colcon
overlay (install/) sourced, DDS discovery kept on this machine unless
ROS_AUTOMATIC_DISCOVERY_RANGE is set to a value. For example:
  scripts/ros_env.sh python -m pytest -n 0 tests/test_dragon_client.py -q
  scripts/ros_env.sh python my_stack.py
In your own shell, `source scripts/setup.bash` gives the same environment.
EOF
  [[ $# -gt 0 ]] || exit 2
  exit 0
fi
# colcon's setup scripts read unset variables: sourced without -u.
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/setup.bash"
exec "$@"
