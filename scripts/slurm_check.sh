#!/usr/bin/env bash
# The Slurm recipes of docs/generating.md and docs/training.md under a real
# scheduler (issue 38). Manual and slow: not part of CI (.ci/run) or ctest.
#   scripts/slurm_check.sh
# Needs root (it installs packages and starts daemons) and a Release build in
# build/ (scripts/run_main.sh or scripts/test.sh makes one), or
# STOWSIM=path/to/stowsim.
#   1. docs: the job files scripts/slurm/generate.sbatch and
#      scripts/slurm/train.sbatch equal, byte for byte, the fenced blocks of
#      docs/generating.md and docs/training.md (the first ```bash block after the
#      first line that names the file);
#   2. installs what is missing of Debian's slurmctld, slurmd, slurm-client and
#      munge (apt-get), and starts a single-node cluster (this host, CPUs=2, one
#      partition, select/cons_tres with CR_CPU, no accounting) and a munged of
#      its own, all in a temporary directory /tmp/stowsim-slurm.XXXXXX (the
#      generated slurm.conf, munge key and socket, state, spool, logs); nothing
#      under /etc is changed and no system daemon is touched;
#   3. generation: submits scripts/slurm/generate.sbatch with
#      `sbatch --wait --array=0-3 --cpus-per-task=1` (8 episodes of
#      scenes/default.yaml, 4 shards, 1 thread per array task, two tasks at a
#      time) and checks with cmp that the 4 shards are byte-identical to those of
#      one `stowsim generate` of the same episodes with --episodes-per-shard 2,
#      which names and fills the same 4 shards;
#   4. training: submits scripts/slurm/train.sbatch with
#      `sbatch --wait --nodes=1 --ntasks=2 --ntasks-per-node=2 --cpus-per-task=1`
#      (2 ranks on this node; 1 epoch, batch 4, no validation) on that dataset and
#      compares it with a loopback 2-rank run of the same training started
#      directly (--world-size 2 --rank R --rendezvous tcp://127.0.0.1:PORT): the
#      weights digests every rank prints, log.csv's losses and the checkpoints'
#      tensor records (weights and Adam state) must agree. The checkpoint files
#      themselves differ in bytes (see the end of this file; docs/training.md).
# Prints PASS/FAIL per check with its time and exits 1 if any check failed (2
# for bad usage). The daemons are stopped on exit; the temporary directory is
# removed after a pass and kept (its path printed) after a failure, for the logs.
# The stowsim binary is copied into the temporary directory and the jobs get it
# as STOWSIM, so a rebuild of build/ while this runs changes nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
STOWSIM=${STOWSIM:-build/apps/stowsim}
[ -x "$STOWSIM" ] || { echo "error: $STOWSIM not built (run scripts/run_main.sh first)" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "error: run as root (installs packages, starts slurmctld/slurmd/munged)" >&2; exit 2; }

START=$SECONDS
RESULTS=()   # "PASS|FAIL  name  (N s)  note"
FAILED=0
STEP=""      # the fatal step in progress, reported as FAIL if the script dies in it
STEP_START=$SECONDS
STATE=""
PIDS=()      # daemons this script started, stopped in reverse order on exit

record() {  # record PASS|FAIL NAME START_SECONDS [NOTE]
  local line
  line=$(printf '%-4s  %-54s %4d s' "$1" "$2" $((SECONDS - $3)))
  [ -n "${4:-}" ] && line+="  ($4)"
  RESULTS+=("$line")
  [ "$1" = PASS ] || FAILED=1
  echo "slurm_check: $line"
}
begin() { STEP=$1; STEP_START=$SECONDS; echo "slurm_check: $1 ..."; }
done_step() { record PASS "$STEP" "$STEP_START" "${1:-}"; STEP=""; }

tails() {  # the last lines of the daemons' logs
  local f
  for f in "$STATE"/munged.log "$STATE"/slurmctld.log "$STATE"/slurmd.log; do
    [ -f "$f" ] || continue
    echo "---- tail of $f"
    tail -n 25 "$f"
  done
}

cleanup() {
  local rc=$? i
  set +e
  if [ -n "$STEP" ]; then
    record FAIL "$STEP" "$STEP_START" "exit status $rc"
    [ -n "$STATE" ] && tails >&2
  fi
  if [ -n "$STATE" ] && [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    # Every job of this private cluster is ours: cancel what still runs.
    if [ -n "$(squeue -h -o %A 2> /dev/null)" ]; then
      squeue -h -o %A | xargs -r scancel --full --quiet 2> /dev/null
      for i in $(seq 1 20); do
        [ -z "$(squeue -h -o %A 2> /dev/null)" ] && break
        sleep 0.5
      done
    fi
  fi
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
    kill "${PIDS[i]}" 2> /dev/null
    wait "${PIDS[i]}" 2> /dev/null
  done
  echo
  echo "slurm_check summary ($((SECONDS - START)) s in all):"
  for i in "${RESULTS[@]}"; do echo "  $i"; done
  [ "$rc" -eq 0 ] && [ "$FAILED" -ne 0 ] && rc=1
  if [ -n "$STATE" ]; then
    if [ "$rc" -eq 0 ]; then
      rm -rf "$STATE"
    else
      echo "slurm_check: logs and data kept in $STATE"
    fi
  fi
  echo "slurm_check: $([ "$rc" -eq 0 ] && echo PASS || echo FAIL)"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

oneline() { tr '\n' ' ' | sed 's/ $//'; }
free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# ---- 1. The job files are the documented ones, byte for byte.
fenced_block() {  # fenced_block DOC FILE: the first ```bash block after the first line naming FILE
  awk -v name="$2" '
    !seen && index($0, name) { seen = 1; next }
    seen && !inside && /^```bash$/ { inside = 1; next }
    inside && /^```$/ { exit }
    inside { print }' "$1"
}
for pair in docs/generating.md:scripts/slurm/generate.sbatch docs/training.md:scripts/slurm/train.sbatch; do
  doc=${pair%%:*} job=${pair#*:} t=$SECONDS
  if [ ! -f "$job" ]; then
    record FAIL "docs: ${job#scripts/slurm/} = the block in $doc" "$t" "$job missing"
  elif cmp -s <(fenced_block "$doc" "$job") "$job"; then
    record PASS "docs: ${job#scripts/slurm/} = the block in $doc" "$t"
  else
    echo "slurm_check: $doc's block differs from $job:" >&2
    diff <(fenced_block "$doc" "$job") "$job" >&2 || true
    record FAIL "docs: ${job#scripts/slurm/} = the block in $doc" "$t" "diff above"
  fi
done

# ---- 2. Packages and a single-node cluster.
STATE=$(mktemp -d /tmp/stowsim-slurm.XXXXXX)
chmod 711 "$STATE"  # munged wants its socket reachable by all (the files in it stay private)
begin "install: slurmctld slurmd slurm-client munge"
missing=()
for p in slurmctld slurmd slurm-client munge; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm_check: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends "${missing[@]}" > "$STATE/apt.log" 2>&1 ||
    { apt-get update > /dev/null && apt-get install -y --no-install-recommends "${missing[@]}" \
      > "$STATE/apt.log" 2>&1; } ||
    { tail -n 20 "$STATE/apt.log" >&2; exit 1; }
  done_step "installed ${missing[*]}"
else
  done_step "already installed"
fi

begin "cluster: munged, slurmctld, slurmd; node idle"
mkdir -p "$STATE"/munge "$STATE"/ctld "$STATE"/spool "$STATE"/bin "$STATE"/gen "$STATE"/train
cp "$STOWSIM" "$STATE/bin/stowsim"
BIN=$STATE/bin/stowsim
HOST=$(hostname -s)

# munged of our own: its key, socket, pid and log in $STATE/munge; root runs it.
dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$STATE/munge/munge.key"
SOCKET=$STATE/munge/munge.socket
/usr/sbin/munged --foreground --key-file="$STATE/munge/munge.key" \
  --socket="$SOCKET" --pid-file="$STATE/munge/munged.pid" --seed-file="$STATE/munge/munged.seed" \
  > "$STATE/munged.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 50); do [ -S "$SOCKET" ] && break; sleep 0.2; done
[ -S "$SOCKET" ] || { echo "error: munged did not create $SOCKET" >&2; exit 1; }
munge --socket="$SOCKET" -n | unmunge --socket="$SOCKET" > /dev/null ||
  { echo "error: munge round trip through $SOCKET failed" >&2; exit 1; }

# RealMemory as slurmd measures it (a larger value would drain the node).
MEMORY=$(/usr/sbin/slurmd -C 2> /dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n 1)
[ -n "$MEMORY" ] || MEMORY=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024))
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
while [ "$SLURMD_PORT" = "$CTLD_PORT" ]; do SLURMD_PORT=$(free_port); done
export SLURM_CONF=$STATE/slurm.conf
cat > "$SLURM_CONF" << EOF
# Generated by scripts/slurm_check.sh: a single-node cluster on $HOST.
ClusterName=stowsim-check
SlurmctldHost=$HOST
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
NodeName=$HOST CPUs=2 RealMemory=$MEMORY State=UNKNOWN
PartitionName=check Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
/usr/sbin/slurmctld -D -f "$SLURM_CONF" > "$STATE/slurmctld.out" 2>&1 &
PIDS+=($!)
/usr/sbin/slurmd -D -f "$SLURM_CONF" > "$STATE/slurmd.out" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 1 60); do
  state=$(sinfo -h -n "$HOST" -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
if [ "$state" != idle ]; then
  echo "error: node $HOST not idle after 60 s (sinfo state: '${state:-no answer}')" >&2
  exit 1
fi
done_step "$HOST idle, CPUs=2 RealMemory=$MEMORY, ports $CTLD_PORT/$SLURMD_PORT"

# ---- 3. Generation: the array job's 4 shards equal one process's.
EPISODES=8 SEED=38 CONFIG=scenes/default.yaml
begin "generate: sbatch --wait --array=0-3 generate.sbatch"
STOWSIM=$BIN STOWSIM_CONFIG=$CONFIG STOWSIM_EPISODES=$EPISODES STOWSIM_SEED=$SEED \
  STOWSIM_OUT=$STATE/gen/slurm \
  sbatch --wait --array=0-3 --cpus-per-task=1 --chdir="$ROOT" \
  --output="$STATE/gen/slurm-%A_%a.out" scripts/slurm/generate.sbatch ||
  { tail -n 5 "$STATE"/gen/slurm-*.out >&2; exit 1; }
done_step "$(cd "$STATE/gen/slurm" && echo *)"

begin "generate: one process, --episodes-per-shard 2"
"$BIN" generate --config "$CONFIG" --episodes "$EPISODES" --seed "$SEED" --episodes-per-shard 2 \
  --threads 2 --quiet --out "$STATE/gen/one" > "$STATE/gen/one.out" 2>&1 ||
  { cat "$STATE/gen/one.out" >&2; exit 1; }
done_step "$(head -n 1 "$STATE/gen/one.out" | sed 's/^[^:]*: //; s/;.*//')"

t=$SECONDS
names_slurm=$(cd "$STATE/gen/slurm" && ls -A)
names_one=$(cd "$STATE/gen/one" && ls -A)
if [ "$names_slurm" != "$names_one" ] || [ "$(echo "$names_one" | wc -l)" -ne 4 ]; then
  record FAIL "generate: Slurm shards = one process's (cmp)" "$t" \
    "files differ: slurm [$(echo "$names_slurm" | oneline)] one [$(echo "$names_one" | oneline)]"
else
  differ=()
  for f in $names_one; do cmp -s "$STATE/gen/slurm/$f" "$STATE/gen/one/$f" || differ+=("$f"); done
  if [ ${#differ[@]} -eq 0 ]; then
    record PASS "generate: Slurm shards = one process's (cmp)" "$t" "4 shards byte-identical"
  else
    record FAIL "generate: Slurm shards = one process's (cmp)" "$t" "differ: ${differ[*]}"
  fi
fi

# ---- 4. Training: the srun job's 2 ranks against a loopback 2-rank run.
TRAIN_ARGS=(--method vulcanvoxel --data "$STATE/gen/slurm" --epochs 1 --batch 4 --val-fraction 0
  --threads 1 --quiet)
begin "train: sbatch --wait --nodes=1 --ntasks=2 train.sbatch"
STOWSIM=$BIN STOWSIM_DATA=$STATE/gen/slurm STOWSIM_RUN=$STATE/train/slurm STOWSIM_EPOCHS=1 \
  STOWSIM_BATCH=4 STOWSIM_VAL_FRACTION=0 MASTER_PORT=$(free_port) \
  sbatch --wait --nodes=1 --ntasks=2 --ntasks-per-node=2 --cpus-per-task=1 --chdir="$ROOT" \
  --output="$STATE/train/slurm.out" scripts/slurm/train.sbatch ||
  { cat "$STATE/train/slurm.out" >&2; exit 1; }
done_step "$(grep -c 'weights digest' "$STATE/train/slurm.out") rank digest lines"

begin "train: loopback, 2 ranks on tcp://127.0.0.1"
PORT=$(free_port)
pids=()
for r in 0 1; do
  env -u WORLD_SIZE -u RANK -u MASTER_ADDR -u MASTER_PORT "$BIN" train "${TRAIN_ARGS[@]}" \
    --out "$STATE/train/loopback" --world-size 2 --rank "$r" --rendezvous "tcp://127.0.0.1:$PORT" \
    > "$STATE/train/loopback.rank$r.out" 2>&1 &
  pids+=($!)
done
codes=()
for p in "${pids[@]}"; do
  c=0
  wait "$p" || c=$?
  codes+=("$c")
done
[ "${codes[*]}" = "0 0" ] ||
  { cat "$STATE"/train/loopback.rank*.out >&2; echo "error: exit codes ${codes[*]}" >&2; exit 1; }
done_step

t=$SECONDS
digests() { sed -n 's/.*rank \([0-9]*\) of 2: epoch \([0-9]*\), weights digest \([0-9a-f]*\).*/\1 \2 \3/p' "$@" | sort; }
d_slurm=$(digests "$STATE/train/slurm.out")
d_loop=$(digests "$STATE"/train/loopback.rank*.out)
distinct=$(echo "$d_slurm"$'\n'"$d_loop" | awk '{print $3}' | sort -u | wc -l)
if [ "$(echo "$d_slurm" | wc -l)" -eq 2 ] && [ "$d_slurm" = "$d_loop" ] && [ "$distinct" -eq 1 ]; then
  record PASS "train: weights digests, Slurm = loopback" "$t" \
    "$(echo "$d_slurm" | awk 'NR == 1 {print $3}')"
else
  record FAIL "train: weights digests, Slurm = loopback" "$t" \
    "slurm [$(echo "$d_slurm" | oneline)] loopback [$(echo "$d_loop" | oneline)]"
fi
t=$SECONDS
losses() { cut -d, -f1-5 "$1/log.csv"; }
if [ -f "$STATE/train/slurm/log.csv" ] &&
  [ "$(losses "$STATE/train/slurm")" = "$(losses "$STATE/train/loopback")" ]; then
  record PASS "train: log.csv losses, Slurm = loopback" "$t" \
    "$(losses "$STATE/train/slurm" | tail -n 1)"
else
  record FAIL "train: log.csv losses, Slurm = loopback" "$t"
fi
# The checkpoint is a libtorch zip archive: one record per tensor (weights and
# Adam state) plus pickled metadata. The metadata holds the history's samples/s
# (timing) and libtorch keys the Adam state by each parameter's address in
# memory, which differs between processes and also reorders the records; so the
# files differ in bytes, and what must agree is the set of tensor records.
t=$SECONDS
tensors() {  # the SHA-256 of each tensor record of a checkpoint, sorted
  python3 - "$1" << 'PY'
import hashlib, sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    names = [n for n in z.namelist() if "/data/" in n and not n.endswith(".pkl")]
    print("\n".join(sorted(hashlib.sha256(z.read(n)).hexdigest() for n in names)))
PY
}
ck_slurm=$STATE/train/slurm/checkpoint.vvckpt ck_loop=$STATE/train/loopback/checkpoint.vvckpt
if cmp -s "$ck_slurm" "$ck_loop"; then
  record PASS "train: checkpoint, Slurm = loopback" "$t" "byte-identical"
elif t_slurm=$(tensors "$ck_slurm") && t_loop=$(tensors "$ck_loop") && [ -n "$t_slurm" ] &&
  [ "$t_slurm" = "$t_loop" ]; then
  record PASS "train: checkpoint tensors, Slurm = loopback" "$t" \
    "$(echo "$t_slurm" | wc -l) records equal; bytes differ from byte $(cmp "$ck_slurm" "$ck_loop" |
      sed 's/.*differ: byte \([0-9]*\).*/\1/'): samples/s, Adam state keyed by address"
else
  record FAIL "train: checkpoint tensors, Slurm = loopback" "$t" "the tensor records differ"
fi
