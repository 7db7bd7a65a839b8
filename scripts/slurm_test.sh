#!/usr/bin/env bash
# A study on a real Slurm scheduler: a single-node cluster on this machine (Debian's Slurm,
# no accounting, no munge), a job array of four tiny runs, one task cut by SIGTERM while it
# shears (it checkpoints and requeues itself, and the requeued task resumes), then
# `study collect`, which must equal byte for byte the table of `study run --jobs 2` on the
# same study file in another directory.
#
#   bash scripts/slurm_test.sh target/release/polydem
#
# Builds nothing. Installs slurmctld, slurmd and slurm-client with apt-get if they are
# missing (as root). Starts its own slurmctld and slurmd on ports 16817/16818 with a
# configuration in a temporary directory (SLURM_CONF), and stops them on exit, also on
# failure. Exit 0: passed; anything else: failed, with the reason on the last line.
set -euo pipefail

fail() { echo "slurm_test: FAILED: $*" >&2; exit 1; }
[ $# -eq 1 ] || fail "usage: $0 POLYDEM_BINARY"
[ -x "$1" ] || fail "$1 is not an executable (build it first: cargo build --release)"
POLYDEM=$(realpath "$1")

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null; then
  [ "$(id -u)" -eq 0 ] || fail "Slurm is not installed and this is not root: apt-get install -y slurmctld slurmd slurm-client"
  echo "slurm_test: installing Slurm (apt-get install -y slurmctld slurmd slurm-client)" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y slurmctld slurmd slurm-client >/dev/null 2>&1 ||
    { apt-get update >/dev/null 2>&1 && apt-get install -y slurmctld slurmd slurm-client >/dev/null 2>&1; } ||
    fail "apt-get install -y slurmctld slurmd slurm-client did not work"
fi
[ "$(id -u)" -eq 0 ] || fail "the single-node cluster runs its daemons as root (SlurmUser=root); run as root"

WORK=$(mktemp -d /tmp/polydem-slurm.XXXXXX)
export SLURM_CONF="$WORK/slurm.conf"
STARTED=0
cleanup() {
  local rc=$?
  if [ "$STARTED" = 1 ]; then
    scontrol shutdown >/dev/null 2>&1 || true
    sleep 1
    for f in "$WORK/slurmd.pid" "$WORK/slurmctld.pid"; do
      [ -s "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
    done
  fi
  if [ $rc -ne 0 ]; then
    echo "slurm_test: logs kept in $WORK" >&2
    tail -n 20 "$WORK/slurmctld.log" "$WORK/slurmd.log" 2>/dev/null | sed 's/^/  /' >&2 || true
  else
    rm -rf "$WORK"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mkdir -p "$WORK/state" "$WORK/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=polydemtest
SlurmctldHost=localhost
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/none
CredType=cred/none
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ReturnToService=2
MinJobAge=600
KillWait=30
NodeName=localhost CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

echo "slurm_test: starting slurmctld and slurmd ($SLURM_CONF)" >&2
STARTED=1
slurmctld -i || fail "slurmctld did not start (see $WORK/slurmctld.log)"
slurmd -N localhost || fail "slurmd did not start (see $WORK/slurmd.log)"
for i in $(seq 1 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null | head -n1 || true)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || fail "the node never became idle (sinfo says '${state:-nothing}')"

# Two tiny packings (100 grains), the study of 4 runs: seed × friction.
for s in 1 2; do
  "$POLYDEM" generate --particles 100 --width 10 --height 10 --seed $s --threads 1 --quiet \
    --out "$WORK/p-s$s.json" >/dev/null || fail "polydem generate --seed $s"
done
cat > "$WORK/tiny.toml" <<TOML
# out is relative: each directory that runs the study gets its own out/.
out = "out"
[base]
velocity = 1.6
strain = 20.0
steady_from = 5.0
every = 200
settle_steps = 2000
threads = 1
checkpoint_every = 0
packing = "$WORK/p-s{seed}.json"
[axes]
seed = [1, 2]
friction = [0.3, 0.5]
TOML

mkdir -p "$WORK/cluster" "$WORK/local"
cd "$WORK/cluster"
SCRIPT=$("$POLYDEM" study slurm "$WORK/tiny.toml" --time 00:10:00 --margin 60) || fail "polydem study slurm"
grep -q -- '--array=0-3' "$SCRIPT" || fail "the script has no --array=0-3"
grep -q -- '--signal=B:TERM@60' "$SCRIPT" || fail "the script has no --signal=B:TERM@60"
JOB=$(sbatch --parsable "$SCRIPT") || fail "sbatch $SCRIPT"
JOB=${JOB%%;*}
echo "slurm_test: submitted job array $JOB" >&2

# Cut task 0 while it shears: SIGTERM to the batch step (polydem study task, exec'd).
RUN0=$("$POLYDEM" study list "$WORK/tiny.toml" | awk -F'\t' '$1 == 0 { print $2 }')
for i in $(seq 1 1200); do
  [ -f "$RUN0/series.csv" ] && [ "$(wc -l < "$RUN0/series.csv")" -ge 20 ] && break
  sleep 0.1
done
[ -f "$RUN0/series.csv" ] || fail "task 0 never started shearing"
# scancel retries while the task is being requeued and may then report "Job can not be
# altered now" (the signal was delivered): the log of task 0 below is what counts.
# A task that has just started refuses the signal for about 10 s ("Job can not be altered
# now"; scancel retries by itself about every 11 s): the runs last longer than that (γ = 20,
# about 30 s each), and the call is retried here too.
for i in $(seq 1 20); do
  scancel --batch --signal=TERM "${JOB}_0" 2>/dev/null && break
  sleep 0.25
done
echo "slurm_test: SIGTERM sent to task ${JOB}_0 at γ $(tail -n1 "$RUN0/series.csv" | cut -d, -f3)" >&2

# Wait for the whole array, at most 10 minutes (a requeued task is eligible again after
# Slurm's requeue delay, about 2 minutes).
for i in $(seq 1 600); do
  [ -z "$(squeue -h -j "$JOB" -o %i 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$JOB" -o %i 2>/dev/null)" ] || { squeue >&2; fail "the array did not finish in 10 minutes"; }

LOG0=$(ls "$WORK/cluster/out"/slurm-*_0.log 2>/dev/null | head -n1)
[ -n "$LOG0" ] || fail "no log of task 0"
grep -q "requeueing ${JOB}_0" "$LOG0" || { cat "$LOG0" >&2; fail "task 0 was not cut and requeued"; }
grep -q "resume in" "$LOG0" || { cat "$LOG0" >&2; fail "the requeued task 0 did not resume"; }
echo "slurm_test: task 0 was cut, requeued itself and resumed:" >&2
grep "study task" "$LOG0" | sed 's/^/  /' >&2
STATUS=$("$POLYDEM" study status "$WORK/tiny.toml")
echo "$STATUS" | sed 's/^/  /' >&2
echo "$STATUS" | grep -q '^4/4 completed' || fail "not every run completed on the cluster"
"$POLYDEM" study collect "$WORK/tiny.toml" >/dev/null || fail "polydem study collect (cluster)"

cd "$WORK/local"
"$POLYDEM" study run "$WORK/tiny.toml" --jobs 2 2>"$WORK/local.log" || { cat "$WORK/local.log" >&2; fail "study run --jobs 2"; }
"$POLYDEM" study collect "$WORK/tiny.toml" >/dev/null || fail "polydem study collect (local)"
for f in collected.csv collected.md collected_seeds.csv; do
  cmp "$WORK/cluster/out/$f" "$WORK/local/out/$f" || fail "$f differs between the Slurm array and study run --jobs 2"
done
echo "slurm_test: passed: the Slurm array (task 0 cut by SIGTERM, requeued, resumed) and study run --jobs 2 collect byte-identical tables" >&2
