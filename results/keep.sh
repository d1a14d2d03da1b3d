#!/bin/sh
# Keeps long runs' resumable state in the repository while they train.
#
#   results/keep.sh [--every SECONDS | --once] RUN_DIR...   (from the crate directory;
#                                                            default every 1800 s)
#
# Each round (`--once`: one round, at once, for a stop): `mphrl snapshot RUN_DIR... --into results/checkpoints` (consistent while the
# runs write), `results/make.sh results/runs` (so the committed tables match the copies, which
# tests/report.rs checks), then a commit of only the snapshotted copies and the reports they
# feed. Nothing else in the working tree is staged or committed. Stop it with Ctrl-C or kill.
# A session can end at any time: with this running, at most one interval of training is redone.
set -u
every=1800
once=false
case "${1:-}" in
  --every) every=$2; shift 2 ;;
  --once) once=true; shift ;;
esac
[ $# -gt 0 ] || { echo "usage: results/keep.sh [--every SECONDS | --once] RUN_DIR..." >&2; exit 2; }
MPHRL=${MPHRL:-target/release/mphrl}
export MPHRL
while true; do
  $once || sleep "$every"
  # Only the runs that have a checkpoint yet (a queue's later runs start later) and whose
  # results are not in results/runs (a finished run moved there has no copy to keep).
  started=$(for d in "$@"; do
    [ -f "$d/checkpoint.bin" ] && [ ! -d "results/runs/$(basename "$(dirname "$d")")/$(basename "$d")" ] && echo "$d"
  done)
  if [ -z "$started" ]; then $once && break; continue; fi
  # The copies are named by each run's configuration name (what `snapshot` prints).
  # shellcheck disable=SC2086
  copied=$("$MPHRL" snapshot $started --into results/checkpoints) || { $once && break; continue; }
  echo "$copied"
  paths=$(echo "$copied" | sed -n 's/.* -> \(results\/checkpoints\/[^/]*\)\/seed-.*/\1/p' | sort -u | tr '\n' ' ')
  # The experiment reports make.sh changed (directories with a table.md; nothing else). A
  # failing make.sh costs the round its reports, never its copies.
  reports=""
  if sh results/make.sh results/runs > /dev/null; then
    for r in $(git status --porcelain -- results | awk '{print $2}' | cut -d/ -f1-2 | sort -u); do
      [ -f "$r/table.md" ] && reports="$reports $r"
    done
  else
    echo "keep.sh: results/make.sh failed; committing the copies without reports" >&2
  fi
  # shellcheck disable=SC2086
  git add $paths $reports && git commit -q -m "results: long runs' checkpoints and reports (results/keep.sh)" -- $paths $reports \
    || echo "keep.sh: commit failed, retrying next round" >&2
  date -u +"keep.sh: committed at %H:%M UTC"
  $once && break
done
