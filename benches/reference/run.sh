#!/usr/bin/env bash
# Installs the pinned reference stack into benches/reference/.venv and writes
# reference.json (in the current directory) for `mphrl bench --reference reference.json`.
# `run.sh --ppo` also installs torch and Stable-Baselines3 (about 5 GB) for the PPO figures.
# `run.sh --fidelity` runs fidelity.py instead (the ant in motion, for `mphrl bench --fidelity
# --mujoco fidelity.json`). Other arguments go to the script (e.g. --window 2 --reps 3).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
req="$here/requirements.txt"
script="$here/reference.py"
if [[ "${1:-}" == "--ppo" ]]; then
    req="$here/requirements-ppo.txt"
    shift
elif [[ "${1:-}" == "--fidelity" ]]; then
    script="$here/fidelity.py"
    shift
fi
[[ -x "$here/.venv/bin/python" ]] || python3 -m venv "$here/.venv"
"$here/.venv/bin/pip" install -q -r "$req"
"$here/.venv/bin/python" "$script" "$@"
