#!/bin/bash
# The README's TensorBoard screenshot, from a real run in the real TensorBoard:
#  1. installs TensorBoard from PyPI in a venv under $WORK and Debian's chromium if missing;
#  2. trains `quickstart` (the point-mass 10-Maze), stops it with SIGTERM midway (exit 75)
#     and resumes it to the end;
#  3. starts TensorBoard on 127.0.0.1 and checks through its HTTP API (the Rust data server
#     it loads by default) and its Python loader that every scalar has each step once and
#     the values of metrics.csv;
#  4. takes a screenshot of its Scalars dashboard with headless chromium: docs/tensorboard.png;
#  5. checks that a TensorBoard watching a run across a resume from an older checkpoint
#     shows each step once, with both of TensorBoard's loaders.
# Output: docs/tensorboard/output.txt. MPHRL_PROFILE=quick builds with the quick profile.
set -euo pipefail
cd "$(dirname "$0")/../.."
CRATE=$(pwd)
WORK=${WORK:-/tmp/mphrl-tensorboard}
PROFILE=${MPHRL_PROFILE:-release}
PORT=${PORT:-16006}
log() { echo "[$(date -u +%H:%M:%S)] $*"; }
exec > >(tee "$CRATE/docs/tensorboard/output.txt") 2>&1

mkdir -p "$WORK"
if [ ! -x "$WORK/venv/bin/tensorboard" ]; then
    log "installing tensorboard in $WORK/venv"
    python3 -m venv "$WORK/venv"
    "$WORK/venv/bin/pip" install -q tensorboard
fi
if ! command -v chromium >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
PY=$WORK/venv/bin/python
log "$("$PY" -m pip list 2>/dev/null | grep -i '^tensorboard ' | tr -s ' ')," \
    "$("$PY" -m pip list 2>/dev/null | grep -i '^tensorboard-data-server' | tr -s ' ')," \
    "$(chromium --version)"

cargo build -q --profile "$PROFILE"
BIN=$CRATE/target/$PROFILE/mphrl
RUNS=$WORK/runs
RUN=$RUNS/quickstart/seed-0
rm -rf "$RUNS"
rows() { if [ -f "$RUN/metrics.csv" ]; then echo $(($(wc -l <"$RUN/metrics.csv") - 1)); else echo 0; fi; }

log "training quickstart; SIGTERM after 100 iterations"
"$BIN" train quickstart --out "$RUN" --quiet 2>/dev/null &
pid=$!
until [ "$(rows)" -ge 100 ]; do sleep 0.2; done
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
log "stopped with exit status $status at $(rows) iterations"
[ "$status" -eq 75 ]
log "resuming"
"$BIN" train quickstart --out "$RUN" --quiet --resume 2>/dev/null | tail -12
ls "$RUN" | grep tfevents

"$WORK/venv/bin/tensorboard" --logdir "$RUNS" --host 127.0.0.1 --port "$PORT" \
    >"$WORK/tensorboard.log" 2>&1 &
tb=$!
trap 'kill "$tb" 2>/dev/null || true' EXIT
URL=http://127.0.0.1:$PORT
for _ in $(seq 120); do
    if curl -sf "$URL/data/runs" | grep -q quickstart; then break; fi
    sleep 1
done
log "TensorBoard serves runs $(curl -sf "$URL/data/runs")"

"$PY" - "$URL" "$RUN" <<'EOF'
import csv, json, sys, urllib.parse, urllib.request
from tensorboard.backend.event_processing import event_accumulator as ea

url, run_dir = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(f"{run_dir}/metrics.csv")))
acc = ea.EventAccumulator(run_dir, size_guidance={ea.SCALARS: 0, ea.TENSORS: 0})
acc.Reload()
for column, tag in [
    ("mean_return", "charts/episodic_return"),
    ("moving_success_rate", "mphrl/moving_success"),
    ("gating_accuracy", "mphrl/gating_accuracy"),
    ("approx_kl", "losses/approx_kl"),
    ("steps_per_second", "charts/SPS"),
]:
    want = [(int(r["timesteps"]), float(r[column])) for r in rows
            if r[column] not in ("", "NaN") and float(r[column]) == float(r[column])]
    query = urllib.parse.urlencode({"run": "quickstart/seed-0", "tag": tag})
    served = json.load(urllib.request.urlopen(f"{url}/data/plugin/scalars/scalars?{query}"))
    steps = [s for _, s, _ in served]
    assert len(steps) == len(set(steps)), f"{tag}: a step shown twice"
    assert steps == [s for s, _ in want], f"{tag}: steps differ from metrics.csv"
    for (_, _, v), (_, x) in zip(served, want):
        assert abs(v - x) <= 1e-6 * max(1.0, abs(x)), (tag, v, x)
    legacy = [e.step for e in acc.Scalars(tag)]
    assert legacy == steps, f"{tag}: the Python loader differs"
    print(f"{tag}: {len(steps)} points, each step once, equal to metrics.csv's {column}")
tasks = sorted(t for t in acc.Tags()["scalars"] if t.startswith("tasks/"))
print("per-task tags:", ", ".join(tasks))
print("text summaries:", [(e.step, len(e.tensor_proto.string_val[0])) for e in acc.Tensors("config")])
EOF

log "screenshot of the Scalars dashboard"
# (The Time Series dashboard draws its cards only once they are scrolled into view, which a
# headless screenshot never does.)
FILTER='episodic_return|mphrl/moving_success|gating_accuracy|approx_kl|tasks_solved'
FILTER=$("$PY" -c 'import sys, urllib.parse; print(urllib.parse.quote(sys.argv[1], safe=""))' "$FILTER")
chromium --headless --no-sandbox --hide-scrollbars --window-size=1500,1000 \
    --virtual-time-budget=30000 --screenshot="$CRATE/docs/tensorboard.png" \
    "$URL/#scalars&tagFilter=$FILTER&_smoothingWeight=0" 2>/dev/null
log "wrote docs/tensorboard.png"

# 5. A TensorBoard that watches a run across a resume from a checkpoint older than the last
# rows (a kill between an iteration's metrics and its checkpoint), with the default loader
# and with the Python one (--load_fast=false): each shows every step once, with the values
# of the redone iteration.
LIVE=$WORK/live
rm -rf "$LIVE"
"$BIN" train point-l-maze-mphrl --out "$LIVE/run" --max-steps 12288 --quiet >/dev/null 2>&1
"$WORK/venv/bin/tensorboard" --logdir "$LIVE" --host 127.0.0.1 --port $((PORT + 1)) \
    --reload_interval 1 >"$WORK/live-fast.log" 2>&1 &
fast=$!
"$WORK/venv/bin/tensorboard" --logdir "$LIVE" --host 127.0.0.1 --port $((PORT + 2)) \
    --reload_interval 1 --load_fast=false >"$WORK/live-legacy.log" 2>&1 &
legacy=$!
trap 'kill "$tb" "$fast" "$legacy" 2>/dev/null || true' EXIT
sleep 10
cp "$LIVE/run/checkpoint.bin" "$LIVE/checkpoint-3.bin"
"$BIN" train point-l-maze-mphrl --out "$LIVE/run" --max-steps 16384 --quiet --resume >/dev/null 2>&1
sleep 6
cp "$LIVE/checkpoint-3.bin" "$LIVE/run/checkpoint.bin"
"$BIN" train point-l-maze-mphrl --out "$LIVE/run" --max-steps 20480 --quiet --resume >/dev/null 2>&1
sleep 20
"$PY" - "$LIVE/run" $((PORT + 1)) $((PORT + 2)) <<'EOF'
import csv, json, sys, urllib.request
rows = list(csv.DictReader(open(f"{sys.argv[1]}/metrics.csv")))
want = [(int(r["timesteps"]), float(r["steps_per_second"])) for r in rows]
for port, name in zip(sys.argv[2:], ["default (Rust data server)", "--load_fast=false"]):
    url = f"http://127.0.0.1:{port}/data/plugin/scalars/scalars?run=run&tag=charts%2FSPS"
    shown = [(s, round(v, 1)) for _, s, v in json.load(urllib.request.urlopen(url))]
    assert shown == want, (name, shown, want)
    print(f"live TensorBoard, {name}: charts/SPS at steps {[s for s, _ in shown]}, "
          "each once, the redone iteration's values")
EOF
