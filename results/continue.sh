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
#    what is there and skipping what finished: seed 0 of every entry of QUEUE in its order,
#    then seeds 1 and 2 of SEEDS. A sweep starts the next entry as soon as a job is free.
# 3. results/keep.sh copies the queue's runs every SECONDS and commits them; once more
#    when the sweep ends or is stopped. Stop it all with one signal to this script's sweep
#    (`pkill -TERM -f 'mphrl sweep'`): each run finishes its iteration and exits resumably.
#    For a benchmark, pause the runs: `pkill -STOP -f 'mphrl train'` (then `-CONT`).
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
MPHRL=${MPHRL:-target/release/mphrl}
export MPHRL
[ -x "$MPHRL" ] || cargo build --release --bin mphrl

# Most important first (issues 24-26; results/README, "Where the long runs stand"): the
# ant 10-Maze pair on `mujoco-motion` (MPHRL's task 1 is what issue 24 still needs), the
# arm's pair through its eight tasks, the ant's single tasks, the arm's variants. The ant's
# runs on `mujoco-motion` are configuration files named apart from the presets' earlier
# runs on `mass-matrix-per-step` (results/runs keeps those under the presets' names).
QUEUE="results/ant-10-maze/mujoco-motion/mphrl.toml 8-pick-place-ppo
results/ant-10-maze/mujoco-motion/ppo.toml 8-pick-place-mphrl
results/ant-l-maze/mujoco-motion/mphrl.toml results/ant-l-maze/mujoco-motion/ppo.toml
results/ant-d-maze/mujoco-motion/mphrl.toml results/ant-d-maze/mujoco-motion/ppo.toml
8-pick-place-action-only 8-pick-place-box-only 8-pick-place-noise-5-20"
SEEDS="results/ant-10-maze/mujoco-motion/mphrl.toml results/ant-10-maze/mujoco-motion/ppo.toml"

# The queue's run directories, as the sweep names them (`--out` of each command).
# shellcheck disable=SC2086
dirs=$( { "$MPHRL" sweep --list --seeds 0 $QUEUE; "$MPHRL" sweep --list --seeds 1,2 $SEEDS; } \
  | sed -n 's/.* --out \([^ ]*\) .*/\1/p')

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

# A stopped sweep (exit 75) stops the queue; one with a failed run goes on to the next.
status=0
# shellcheck disable=SC2086
nice -n 10 "$MPHRL" sweep --jobs "$jobs" --seeds 0 $QUEUE || status=$?
[ "$status" -eq 75 ] && exit 75
# shellcheck disable=SC2086
nice -n 10 "$MPHRL" sweep --jobs "$jobs" --seeds 1,2 $SEEDS || status=$?
exit "$status"
