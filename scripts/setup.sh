#!/usr/bin/env bash
# Create (or update) the project's .venv: pinned dependencies, then the BoB packages in editable mode;
# then what the tests of a ROS user's view need: the real ROS 2 Jazzy CLI (`ros2`, launch included) in
# .ros2cli/, built from ../shared/tools/ros2cli, and Debian's chromium for the browser-view test.
# Idempotent: a second run with unchanged requirements and package manifests does nothing (about 1 s).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
cli="$root/.ros2cli"
# shared/ sits beside the checkout; a clone made elsewhere from such a checkout finds it beside its origin.
shared_dir() {
  local origin
  origin=$(git -C "$root" config --get remote.origin.url 2>/dev/null || true)
  if [ ! -d "$root/../shared" ] && [ -d "$origin/../shared" ]; then
    echo "$origin/../shared"
  else
    echo "$root/../shared"
  fi
}
cli_tools="$(shared_dir)/tools/ros2cli"
packages=(interfaces/bob_interfaces src/bob_agent src/bob_target src/bob_metrics src/bob_sim src/bob_buoy)
python=${PYTHON:-python3}

stamp_of() {
  (cd "$root" && cat scripts/requirements.txt scripts/setup.sh \
    $(for p in "${packages[@]}"; do echo "$p/setup.py $p/package.xml"; done) | sha256sum | cut -d' ' -f1)
}

fail() {
  echo "setup: $*" >&2
  exit 1
}

setup_venv() {
  echo "setup: preparing $venv (log: $venv/setup.log)" >&2
  [ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
  log="$venv/setup.log"
  : > "$log"
  pip_install() {
    if ! "$venv/bin/python" -m pip install --disable-pip-version-check "$@" >> "$log" 2>&1; then
      tail -n 40 "$log" >&2
      fail "pip install $* failed (full log: $log)"
    fi
  }
  pip_install --upgrade "pip>=24"
  pip_install -r "$root/scripts/requirements.txt"
  editable=()
  for p in "${packages[@]}"; do editable+=(-e "$root/$p"); done
  pip_install --no-deps --no-build-isolation "${editable[@]}"
}

# The ros2 CLI in its own venv, as on a ROS user's machine; visualization_msgs, diagnostic_msgs and
# nav_msgs too (a stock Jazzy install has them), so that `ros2 topic echo` decodes /swarm/markers,
# /diagnostics and an Odometry pose.
setup_cli() {
  [ -f "$cli_tools/install.sh" ] || fail "no $cli_tools/install.sh (the checkout, or the checkout it was cloned from, must sit beside shared/)"
  bash "$cli_tools/install.sh" "$cli"
  local msgs
  for msgs in visualization_msgs diagnostic_msgs nav_msgs; do
    "$cli/bin/python" -c "import $msgs.msg" 2>/dev/null && continue
    "$cli/bin/python" -m pip install -q --disable-pip-version-check \
      "$(grep "^ros-jazzy-${msgs//_/-}==" "$root/scripts/requirements.txt")" >> "$cli/ros2cli-install.log" 2>&1 \
      || fail "pip install of $msgs into $cli failed (log: $cli/ros2cli-install.log)"
  done
  # bob_buoy's launch-time dependency (buoy.launch.py checks the buoy's YAML, geofence in metres included),
  # as rosdep installs python3-pymap3d beside a ROS install.
  "$cli/bin/python" -c "import pymap3d" 2>/dev/null \
    || "$cli/bin/python" -m pip install -q --disable-pip-version-check "$(grep '^pymap3d==' "$root/scripts/requirements.txt")" \
      >> "$cli/ros2cli-install.log" 2>&1 || fail "pip install of pymap3d into $cli failed (log: $cli/ros2cli-install.log)"
}

setup_chromium() {
  command -v chromium > /dev/null && [ -d /usr/share/fonts/truetype/dejavu ] && return 0
  [ "$(id -u)" -eq 0 ] || fail "chromium is missing and installing it needs root: apt-get install chromium"
  echo "setup: installing Debian's chromium and a font (for the browser-view test)" >&2
  { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium fonts-dejavu-core; } \
    > "$venv/chromium-install.log" 2>&1 || { tail -n 20 "$venv/chromium-install.log" >&2; fail "apt-get install chromium failed"; }
}

stamp_file="$venv/.bob-setup-stamp"
want=$(stamp_of)
if ! { [ -x "$venv/bin/python" ] && [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$want" ]; }; then
  setup_venv
  echo "$want" > "$stamp_file"
  echo "setup: done" >&2
fi
setup_cli
setup_chromium
