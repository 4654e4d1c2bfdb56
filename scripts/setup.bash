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
# Prepend the ':'-separated list $2 to the variable $1, each entry once (entries already there
# move to the front), as colcon's setup scripts do.
_dragon_prepend() {
  local name="$1" list="$2" current entry kept=""
  current="${!name-}"
  local IFS=':'
  for entry in $current; do
    [[ -n "$entry" && ":$list:" != *":$entry:"* ]] && kept="${kept:+$kept:}$entry"
  done
  export "$name=$list${kept:+:$kept}"
}
# build/dragon_env.bash (scripts/write_env_cache.sh, written by make setup) holds what colcon's
# scripts and the venv's wheel bootstrapper would set; it is used while newer than the install
# tree's local_setup.bash (rewritten by every colcon build), else colcon's scripts are sourced.
# DRAGON_ENV_CACHE=0 forces the latter.
if [[ "${DRAGON_ENV_CACHE:-1}" != 0 \
      && "$_dragon_root/build/dragon_env.bash" -nt "$_dragon_root/install/local_setup.bash" ]]; then
  # shellcheck disable=SC1091
  source "$_dragon_root/build/dragon_env.bash"
else
  # shellcheck disable=SC1091
  source "$_dragon_root/install/setup.bash"
fi
unset -f _dragon_prepend
unset _dragon_root
