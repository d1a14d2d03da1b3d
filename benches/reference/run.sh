#!/usr/bin/env bash
# Installs the pinned reference stack into benches/reference/.venv and writes
# reference.json (in the current directory) for `mphrl bench --reference reference.json`.
# `run.sh --ppo` also installs torch and Stable-Baselines3 (about 5 GB) for the PPO figures.
# `run.sh --fidelity` runs fidelity.py instead (the ant in motion, for `mphrl bench --fidelity
# --mujoco fidelity.json`). `run.sh --package` installs the Python package from ../../python
# (a release build, some minutes) and EnvPool, and runs package.py (the package's env steps/s
# beside EnvPool's and Gymnasium's ants). Other arguments go to the script (e.g. --window 2 --reps 3).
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
elif [[ "${1:-}" == "--package" ]]; then
    req="$here/requirements-package.txt"
    script="$here/package.py"
    shift
fi
[[ -x "$here/.venv/bin/python" ]] || python3 -m venv "$here/.venv"
"$here/.venv/bin/pip" install -q -r "$req"
if [[ "$script" == "$here/package.py" ]]; then
    "$here/.venv/bin/pip" install -q "$here/../../python"
fi
"$here/.venv/bin/python" "$script" "$@"
