#!/bin/bash
# A sweep on a real single-node Slurm cluster on loopback, with a preemption:
#  1. installs Debian's slurm-wlm and munge if missing, starts munged, slurmctld and slurmd
#     (one node, 127.0.0.1, state under $WORK);
#  2. writes the sweep's job array with `mphrl sweep ... --slurm` and submits it;
#  3. once array task 1 has checkpointed a few iterations, preempts it (`scontrol requeue`):
#     Slurm signals the task, its run stops after the iteration in progress and exits 75,
#     and the task goes back to the queue and resumes the run from its checkpoint; task 2
#     gets its time-limit warning (`scancel --batch --signal=USR1`, what
#     `--signal=B:USR1@90` sends), stops the same way and requeues itself;
#  4. waits for every task, then runs the same sweep directly (no Slurm) and checks that
#     every run's checkpoint, tasks.csv and metrics.csv (but its wall-clock steps/s column)
#     are byte-identical;
#  5. stops the daemons it started.
# Run as root from anywhere: bash benches/slurm/run.sh (output: benches/slurm/output.txt).
# Not part of `cargo test`: it installs packages and starts daemons. MPHRL_PROFILE=quick
# builds with the quick profile (default: release).
set -euo pipefail
cd "$(dirname "$0")/../.."
CRATE=$(pwd)
WORK=${WORK:-/tmp/mphrl-slurm}
PROFILE=${MPHRL_PROFILE:-release}
SEEDS=0..3
STEPS=163840 # 40 iterations of 4096 steps per run
PRESET=point-l-maze-mphrl
exec > >(tee "$CRATE/benches/slurm/output.txt") 2>&1

log() { echo "[$(date -u +%H:%M:%S)] $*"; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
log "$(slurmctld -V), $(munged -V 2>&1 | head -1)"

log "building mphrl ($PROFILE)"
cargo build -q --profile "$PROFILE"
BIN=$CRATE/target/$PROFILE/mphrl

rm -rf "$WORK"
mkdir -p "$WORK"/{state,spool,log,munge}
NODE=localnode
HOST=$(hostname -s)
cat >"$WORK/slurm.conf" <<EOF
ClusterName=mphrl-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobRequeue=1
ReturnToService=2
KillWait=30
NodeName=$NODE NodeAddr=127.0.0.1 NodeHostname=$HOST CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$WORK/slurm.conf

# munge: a key of this test's own and a socket under $WORK.
MUNGE_SOCKET=$WORK/munge/munge.socket
if [ ! -f /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key
fi
munged --force --socket="$MUNGE_SOCKET" --pid-file="$WORK/munge/munged.pid" \
    --log-file="$WORK/log/munged.log" --seed-file="$WORK/munge/munge.seed"
# Slurm's munge plugin finds the socket through AuthInfo.
echo "AuthInfo=socket=$MUNGE_SOCKET" >>"$WORK/slurm.conf"

stop_daemons() {
    for pidfile in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
        if [ -f "$pidfile" ]; then kill "$(cat "$pidfile")" 2>/dev/null || true; fi
    done
}
trap stop_daemons EXIT
slurmctld -i
slurmd -N "$NODE"
for _ in $(seq 60); do
    if sinfo -h -o %T 2>/dev/null | grep -q idle; then break; fi
    sleep 1
done
log "cluster up: $(sinfo -h -o '%P %D %c %T')"

OUT=$WORK/slurm-runs
log "writing the job array"
"$BIN" sweep $PRESET --seeds $SEEDS --max-steps $STEPS --out "$OUT" --slurm "$WORK/sweep.sbatch"
grep '^#SBATCH' "$WORK/sweep.sbatch"
JOB=$(sbatch --parsable "$WORK/sweep.sbatch")
log "submitted job array $JOB"

rows() { if [ -f "$1/metrics.csv" ]; then echo $(($(wc -l <"$1/metrics.csv") - 1)); else echo 0; fi; }
wait_rows() { until [ "$(rows "$1")" -ge 5 ]; do sleep 0.2; done; }
# Waits until array task $1 is back in the queue (PENDING), and says how far its run got.
wait_requeued() {
    for _ in $(seq 600); do
        if [ "$(squeue -h -j "${JOB}_$1" -o %T 2>/dev/null || true)" = PENDING ]; then
            log "task ${JOB}_$1 requeued (PENDING, $(squeue -h -j "${JOB}_$1" -o %r)) with" \
                "$(rows "$OUT/$PRESET/seed-$1") iterations checkpointed"
            return
        fi
        sleep 0.2
    done
    log "task ${JOB}_$1 was not requeued"
    exit 1
}
# Task 1: a preemption (Slurm signals every process of the task with SIGTERM and requeues
# it, --requeue). Task 2: the warning before a time limit (--signal=B:USR1@90 sends USR1 to
# the batch script alone, which forwards it to the sweep, which forwards it to the run; the
# script then requeues its task itself).
wait_rows "$OUT/$PRESET/seed-1"
log "task ${JOB}_1 at $(rows "$OUT/$PRESET/seed-1") iterations: preempting it (scontrol requeue ${JOB}_1)"
scontrol requeue "${JOB}_1"
wait_rows "$OUT/$PRESET/seed-2"
log "task ${JOB}_2 at $(rows "$OUT/$PRESET/seed-2") iterations: its time-limit warning" \
    "(scancel --batch --signal=USR1 ${JOB}_2)"
scancel --batch --signal=USR1 "${JOB}_2"
wait_requeued 1
wait_requeued 2

for _ in $(seq 1800); do
    if [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ]; then break; fi
    sleep 1
done
[ -z "$(squeue -h -j "$JOB")" ] || { log "the job array did not finish"; exit 1; }
log "every array task has ended"
for f in "$OUT"/slurm-*.out; do
    echo "--- $(basename "$f")"
    grep -v '^$' "$f" | grep -v INFO || true
done
for task in 1 2; do
    echo "--- $PRESET/seed-$task/train.log"
    grep -E '^\$|SIGUSR1|SIGTERM|stopped|done|training' "$OUT/$PRESET/seed-$task/train.log"
done
grep -q 'SIGTERM' "$OUT/$PRESET/seed-1/train.log" || { log "run 1 saw no SIGTERM"; exit 1; }
grep -q 'SIGUSR1' "$OUT/$PRESET/seed-2/train.log" || { log "run 2 saw no SIGUSR1"; exit 1; }
if grep -q 'stopped by a signal' "$OUT/slurm-${JOB}_0.out"; then
    log "task 0 was stopped too"
    exit 1
fi

log "running the same sweep directly"
DIRECT=$WORK/direct-runs
"$BIN" sweep $PRESET --seeds $SEEDS --max-steps $STEPS --out "$DIRECT" | grep -v INFO
# metrics.csv without steps_per_second (column 18, wall-clock).
metrics() { cut -d, -f1-17,19- "$1/metrics.csv"; }
for seed in 0 1 2; do
    a=$OUT/$PRESET/seed-$seed
    b=$DIRECT/$PRESET/seed-$seed
    cmp "$a/checkpoint.bin" "$b/checkpoint.bin"
    cmp "$a/tasks.csv" "$b/tasks.csv"
    cmp <(metrics "$a") <(metrics "$b")
    log "seed $seed: $(rows "$a") iterations; checkpoint, tasks.csv and metrics.csv identical to the direct run"
done
log "ok: the sweep ran on Slurm with a preemption and requeue, and gave the direct run's results"
