#!/usr/bin/env bash
# Create or refresh .venv with everything impulse_ros needs; prints the venv path.
# Re-installs only when requirements.txt or setup.py changed since the last run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${IMPULSE_VENV:-$root/.venv}"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
  echo "[venv] creating $venv" >&2
  "$python" -m venv "$venv"
fi
stamp="$venv/.impulse_ros_stamp"
want="$(cat "$root/requirements.txt" "$root/setup.py" | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null || true)" != "$want" ]; then
  echo "[venv] installing requirements (first run takes about a minute)" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/requirements.txt" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps -e "$root" >&2
  echo "$want" > "$stamp"
fi
echo "$venv"
