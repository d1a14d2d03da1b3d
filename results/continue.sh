#!/bin/sh
# Continues the long runs in their priority order, unattended, on this machine or a new one
# (which has nothing but the repository):
#
#   results/continue.sh [--jobs N] [--every SECONDS]   (from the crate directory; 2 jobs,
#                                                        copies every 900 s)
#
# 1. Every run of the queue that runs/ lacks is copied there from the repository: its
#    resumable copy in results/checkpoints, so it resumes where the repository left it
#    (`run.lock` dropped: no process owns it), or its files in results/runs if it finished.
# 2. `mphrl sweep` runs the queue below, `--jobs` at a time under `nice -n 10`, resuming
#    what is there and skipping what finished, in the queue's order (each entry with its
#    seeds, `WHAT@SEEDS`). The sweep starts the next entry as soon as a job is free.
# 3. results/keep.sh copies the queue's runs every SECONDS and commits them; once more
#    when the sweep ends or is stopped. Stop it all with one signal to this script's sweep
#    (`pkill -TERM -f 'mphrl sweep'`; with MPHRL=/tmp/mphrl-x, `pkill -TERM -f 'mphrl-x
#    sweep'`): each run finishes its iteration and exits resumably. For a benchmark, pause
#    the runs: `pkill -STOP -f 'mphrl train'` (then `-CONT`).
#
# MPHRL names the binary (default: this checkout's release build, built first). A binary
# copied elsewhere keeps the runs on one code version while the checkout changes.
set -eu
jobs=2
every=900
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --every) every=$2; shift 2 ;;
    *) echo "usage: results/continue.sh [--jobs N] [--every SECONDS]" >&2; exit 2 ;;
  esac
done
# The checkout's own build unless MPHRL names another (cargo does nothing if it is fresh).
if [ -z "${MPHRL:-}" ]; then
  cargo build --release --bin mphrl
  MPHRL=target/release/mphrl
fi
export MPHRL

# Most important first (issues 24-26; results/README, "Where the long runs stand"): the
# ant 10-Maze pair on `mujoco-motion` and the arm's pair through its eight tasks (seed 0),
# the ant's single tasks, the arm's Action-only run (under way), seeds 1 and 2 of the ant
# 10-Maze pair (issue 25's order), then the arm's other variants. The ant's runs on
# `mujoco-motion` are configuration files named apart from the presets' earlier runs on
# `mass-matrix-per-step` (results/runs keeps those under the presets' names).
ant10=results/ant-10-maze/mujoco-motion
QUEUE="$ant10/mphrl.toml@0 8-pick-place-ppo@0 $ant10/ppo.toml@0 8-pick-place-mphrl@0
results/ant-l-maze/mujoco-motion/mphrl.toml@0 results/ant-l-maze/mujoco-motion/ppo.toml@0
results/ant-d-maze/mujoco-motion/mphrl.toml@0 results/ant-d-maze/mujoco-motion/ppo.toml@0
8-pick-place-action-only@0 $ant10/mphrl.toml@1 $ant10/ppo.toml@1
$ant10/mphrl.toml@2 $ant10/ppo.toml@2 8-pick-place-box-only@0 8-pick-place-noise-5-20@0"

# The queue's run directories, as the sweep names them (`--out` of each command).
# shellcheck disable=SC2086
dirs=$("$MPHRL" sweep --list $QUEUE | sed -n 's/.* --out \([^ ]*\) .*/\1/p')

# A run runs/ lacks starts from its resumable copy, or, finished, from its files in
# results/runs (which the sweep then skips).
for run in $dirs; do
  [ -e "$run" ] && continue
  for copy in "results/checkpoints/${run#runs/}" "results/runs/${run#runs/}"; do
    [ -d "$copy" ] || continue
    mkdir -p "$(dirname "$run")"
    cp -r "$copy" "$run"
    rm -f "$run/run.lock"
    break
  done
done
# shellcheck disable=SC2086
sh results/keep.sh --every "$every" $dirs &
keep=$!
# shellcheck disable=SC2086
finish() { kill "$keep" 2>/dev/null || true; sh results/keep.sh --once $dirs; }
trap finish EXIT
trap 'exit 75' INT TERM

# shellcheck disable=SC2086
nice -n 10 "$MPHRL" sweep --jobs "$jobs" $QUEUE
