#!/usr/bin/env bash
# Create (or update) the project's .venv: pinned dependencies, then the BoB packages in editable mode.
# Idempotent: a second run with unchanged requirements and package manifests does nothing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
packages=(interfaces/bob_interfaces src/bob_agent src/bob_target src/bob_metrics src/bob_sim)
python=${PYTHON:-python3}

stamp_of() {
  (cd "$root" && cat scripts/requirements.txt scripts/setup.sh \
    $(for p in "${packages[@]}"; do echo "$p/setup.py $p/package.xml"; done) | sha256sum | cut -d' ' -f1)
}

stamp_file="$venv/.bob-setup-stamp"
want=$(stamp_of)
if [ -x "$venv/bin/python" ] && [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$want" ]; then
  exit 0
fi

echo "setup: preparing $venv (log: $venv/setup.log)" >&2
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
log="$venv/setup.log"
: > "$log"
pip_install() {
  if ! "$venv/bin/python" -m pip install --disable-pip-version-check "$@" >> "$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "setup: pip install $* failed (full log: $log)" >&2
    exit 1
  fi
}
pip_install --upgrade "pip>=24"
pip_install -r "$root/scripts/requirements.txt"
editable=()
for p in "${packages[@]}"; do editable+=(-e "$root/$p"); done
pip_install --no-deps --no-build-isolation "${editable[@]}"
echo "$want" > "$stamp_file"
echo "setup: done" >&2
