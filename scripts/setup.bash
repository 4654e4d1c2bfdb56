# Source this file (bash) to use the workspace by hand: `source scripts/setup.bash`.
# The venv's Python first on PATH, the colcon overlay sourced, and DDS discovery kept on this
# machine unless ROS_AUTOMATIC_DISCOVERY_RANGE is already set to a value (empty counts as unset:
# rmw reads it as its default, which multicasts off the machine). install/setup.bash alone does
# not do the last part: it is colcon's, and dragon_msgs, which other stacks build, must not
# impose a discovery range on them.
_dragon_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ ! -f "$_dragon_root/install/setup.bash" ]]; then
  echo "scripts/setup.bash: $_dragon_root/install/setup.bash is missing; run 'make setup' first" >&2
  return 2 2>/dev/null || exit 2
fi
export VIRTUAL_ENV="$_dragon_root/.venv"
case ":$PATH:" in *":$_dragon_root/.venv/bin:"*) ;; *) export PATH="$_dragon_root/.venv/bin:$PATH" ;; esac
if [[ -z "${ROS_AUTOMATIC_DISCOVERY_RANGE// /}" ]]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
fi
# shellcheck disable=SC1091
source "$_dragon_root/install/setup.bash"
unset _dragon_root
