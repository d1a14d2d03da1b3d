#!/bin/sh
# Rebuilds results/ from run directories.
#
#   results/make.sh [RUNS]   (run from the crate directory; RUNS defaults to `runs`)
#
# The runs come from `mphrl sweep PRESET... --seeds 0..5 --out RUNS` (see README.md,
# "Reproducing the paper"). Each finished or interrupted run's config.toml, tasks.csv and
# metrics.csv are copied to results/runs/PRESET/seed-S/ (small; checkpoints stay behind),
# then `mphrl report` writes one table and one figure per experiment from those copies,
# so the reports can be remade from the committed files alone with `results/make.sh results/runs`.
# The long runs still training are read from results/checkpoints/PRESET/seed-S/ (their
# resumable copies, see results/README.md), so their tables show how far they got.
set -e
RUNS=${1:-runs}
MPHRL=${MPHRL:-target/release/mphrl}
if [ "$RUNS" != results/runs ]; then
  for d in "$RUNS"/*/seed-*; do
    [ -f "$d/config.toml" ] || continue
    dest=results/runs/$(basename "$(dirname "$d")")/$(basename "$d")
    mkdir -p "$dest"
    for f in config.toml tasks.csv metrics.csv; do
      [ -f "$d/$f" ] && cp "$d/$f" "$dest/"
    done
  done
fi
report() { # report NAME PRESET... (made once the first PRESET, the experiment's own, has runs)
  name=$1; shift
  dirs=""
  for p in "$@"; do
    # Unfinished long runs are reported from their committed resumable copies.
    for d in results/runs/"$p"/seed-* results/checkpoints/"$p"/seed-*; do
      [ -f "$d/config.toml" ] && dirs="$dirs $d"
    done
    [ -n "$dirs" ] || { echo "$name: no runs yet"; return; }
  done
  # shellcheck disable=SC2086
  "$MPHRL" report $dirs --out "results/$name" > /dev/null && echo "results/$name"
}
for w in point ant; do
  report $w-l-maze $w-l-maze-mphrl $w-l-maze-ppo
  report $w-d-maze $w-d-maze-mphrl $w-d-maze-ppo
  report $w-10-maze $w-10-maze-mphrl $w-10-maze-ppo
  for x in a b c d e; do report $w-10-maze-noise-$x $w-10-maze-noise-$x $w-10-maze-ppo; done
  report $w-10-maze-corner-confusion $w-10-maze-corner-confusion $w-10-maze-ppo
  for x in extra hv-corridors velocity; do report $w-10-maze-$x $w-10-maze-$x $w-10-maze-ppo; done
  report $w-10-maze-oracle $w-10-maze-oracle
  report $w-10-maze-gating-transfer $w-10-maze-gating-transfer $w-10-maze-ppo
  report $w-10-maze-subpolicy-reinit $w-10-maze-subpolicy-reinit $w-10-maze-ppo
  report $w-10-maze-coupled $w-10-maze-coupled
  report $w-10-maze-experience-10 $w-10-maze-experience-10
  report $w-10-maze-experience-6 $w-10-maze-experience-6
  report $w-10-maze-v2 $w-10-maze-v2-mphrl $w-10-maze-v2-ppo
  report $w-10-maze-v2-learned $w-10-maze-v2-learned $w-10-maze-v2-ppo
done
# The ant 10-Maze on `mujoco-motion` (the presets' setting since 2026-12-19; its runs began as
# task-1 runs and went on, README "More tasks for a run").
report ant-10-maze-mujoco-motion ant-10-maze-mujoco-motion-mphrl ant-10-maze-mujoco-motion-ppo
# The single tasks on it (results/ant-{l,d}-maze/mujoco-motion/*.toml, named apart likewise).
report ant-l-maze-mujoco-motion ant-l-maze-mujoco-motion-mphrl ant-l-maze-mujoco-motion-ppo
report ant-d-maze-mujoco-motion ant-d-maze-mujoco-motion-mphrl ant-d-maze-mujoco-motion-ppo
report 8-pick-place 8-pick-place-mphrl 8-pick-place-ppo
report 8-pick-place-noise-5-20 8-pick-place-noise-5-20 8-pick-place-ppo
report 8-pick-place-box-only 8-pick-place-box-only 8-pick-place-ppo
report 8-pick-place-action-only 8-pick-place-action-only 8-pick-place-ppo
# PNG copies only for the headline figures (the SVGs hold every figure and are smaller).
find results \( -name curves.png -o -name tasks.png \) ! -path "*-10-maze/*" ! -path "*pick-place*" -delete
