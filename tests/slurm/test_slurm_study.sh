#!/bin/sh
# A 12-run study on a real single-node Slurm: munged with a temporary key and socket, slurmctld
# and slurmd in the foreground as root from a slurm.conf in a temporary folder (its state,
# spool, logs and pid files there too, two free ports); the study planned, run as a 3-task
# array of shards (scripts/slurm/study.sbatch) and merged by a job that depends on it
# (afterok); the merged tables.md must equal a local one-machine run's byte for byte. Every
# daemon is stopped by its pid at the end, also when the test fails. Exit 77: skipped (not root,
# or slurm-wlm/munge absent: scripts/bootstrap --with slurm).
#   test_slurm_study.sh FFMPC SOURCE_DIR
set -eu

ffmpc=$1
source_dir=$2
skip() { echo "skipped: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "the Slurm test starts slurmctld and slurmd as root: run it as root"
for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel; do
  command -v "$tool" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin"
  command -v "$tool" >/dev/null 2>&1 ||
    skip "$tool is missing: scripts/bootstrap --with slurm installs slurm-wlm and munge"
done

tmp=$(mktemp -d /tmp/ffmpc-slurm-test.XXXXXX)
pids=""
stop_all() {
  status=$?
  # The jobs first (their steps would outlive slurmd), then each daemon by its pid.
  if [ -f "$tmp/slurm.conf" ]; then
    SLURM_CONF=$tmp/slurm.conf scancel --quiet --full "--user=$(id -un)" 2>/dev/null || true
  fi
  for pid in $pids; do kill "$pid" 2>/dev/null || true; done
  for pid in $pids; do
    i=0
    while kill -0 "$pid" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    for log in "$tmp"/*.log "$tmp"/out/*; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 30 "$log"; }
    done
  fi
  rm -rf "$tmp"
  exit "$status"
}
trap stop_all EXIT
trap 'exit 1' INT TERM

# munged with its own key, socket, pid, seed and log files.
mungekey --create --keyfile="$tmp/munge.key" --bits=1024
chmod 600 "$tmp/munge.key"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" \
  --pid-file="$tmp/munged.pid" --seed-file="$tmp/munge.seed" --log-file="$tmp/munged.log" \
  > "$tmp/munged.out" 2>&1 &
pids="$pids $!"
i=0
while [ ! -S "$tmp/munge.sock" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
[ -S "$tmp/munge.sock" ] || { echo "munged did not start"; exit 1; }

node=$(hostname -s)
cpus=$(nproc)
# Two free ports (not Slurm's defaults), so that two suites on one machine do not collide.
ports=$(python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')
ctld_port=${ports% *}
slurmd_port=${ports#* }
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/out"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=ffmpctest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ffmpc Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$tmp/slurmctld.out" 2>&1 &
pids="$pids $!"
slurmd -D -f "$SLURM_CONF" -N "$node" > "$tmp/slurmd.out" 2>&1 &
pids="$pids $!"
i=0
until sinfo -h -o %T 2>/dev/null | grep -q idle; do
  i=$((i + 1))
  [ $i -lt 300 ] || { echo "the node did not become idle"; sinfo || true; exit 1; }
  sleep 0.1
done

# The study: 12 short runs (3 seeds x 2 tilts x with, without the PID).
sed -e "s#\"../robots/#\"$source_dir/robots/#" -e "s#\"cyclonedds/#\"$source_dir/configs/cyclonedds/#" \
  "$source_dir/configs/polishing_force_feedback.toml" \
  > "$tmp/tiny.toml"
cat > "$tmp/study.toml" <<STUDY
[study]
configs = ["tiny.toml"]
pid = [true, false]
seeds = [19, 71, 3]
tilts_deg = [0.0, 2.0]
set = ["plant.duration=3.05"]
STUDY
"$ffmpc" study "$tmp/study.toml" --plan "$tmp/planned" > "$tmp/plan.out"
started=$(date +%s)
array=$(FFMPC=$ffmpc sbatch --parsable --array=0-2 --cpus-per-task=1 --chdir="$tmp" \
  --output="$tmp/out/shard-%a.out" "$source_dir/scripts/slurm/study.sbatch" "$tmp/planned")
merge=$(FFMPC=$ffmpc sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --chdir="$tmp" --output="$tmp/out/merge.out" "$source_dir/scripts/slurm/study.sbatch" \
  --merge "$tmp/planned")
echo "submitted the array $array and the merge $merge"

# Bounded wait for the merge job's end.
state=""
i=0
while :; do
  state=$(scontrol show job "$merge" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  case "$state" in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE)
      break ;;
  esac
  i=$((i + 1))
  [ $i -lt 1800 ] || { echo "the merge job did not end within 180 s (state $state)"; exit 1; }
  sleep 0.1
done
echo "the merge job ended $state after $(($(date +%s) - started)) s"
[ "$state" = COMPLETED ] || { cat "$tmp/out/"*; exit 1; }
for shard in 0 1 2; do
  grep -q "runs on 1 threads" "$tmp/out/shard-$shard.out" ||
    { echo "shard $shard ran nothing"; cat "$tmp/out/shard-$shard.out"; exit 1; }
done
grep -q "12 runs, 0 failed" "$tmp/out/merge.out" || { cat "$tmp/out/merge.out"; exit 1; }

# The same study on this machine, from the same config path: the same tables.
"$ffmpc" study "$tmp/study.toml" --out "$tmp/local" --threads 2 > "$tmp/local.out" 2>&1 ||
  { cat "$tmp/local.out"; exit 1; }
cmp "$tmp/planned/tables.md" "$tmp/local/tables.md" ||
  { diff "$tmp/planned/tables.md" "$tmp/local/tables.md" || true; exit 1; }
echo "the merged tables equal the local run's ($(grep -c . "$tmp/planned/tables.md") lines)"
