#!/usr/bin/env bash
# A throw-away one-node Slurm cluster on this machine, from Debian 12's
# packages (slurm-wlm 22.05, munge, openmpi-bin), for CI to run batch scripts.
#
#   tests/slurm/cluster.sh start DIR     write DIR/slurm.conf, start munged,
#                                        slurmctld and slurmd (as the current
#                                        user, root), wait until the node is
#                                        idle; prints one line on stdout:
#                                          export SLURM_CONF=DIR/slurm.conf
#                                        so: eval "$(tests/slurm/cluster.sh start DIR)"
#   tests/slurm/cluster.sh stop DIR      stop the daemons started in DIR; never
#                                        fails if they are already gone
#   tests/slurm/cluster.sh selftest DIR  start, run a job with sbatch --wait
#                                        (srun, Open MPI's mpirun and an MPI
#                                        program inside), check its output
#                                        and that a failing job's exit code
#                                        comes back, stop
#
# Everything lives under DIR: the configuration, munge's key, socket and
# seed, Slurm's state and spool directories, the logs and the pid files.
# Nothing under /etc, /run or /var is touched, so a system Slurm or munge
# keeps working, and the ports are chosen free (from 16817/16818 up).
#
# Environment: SLURM_START_TIMEOUT (seconds `start` waits for the node,
# default 60), SLURM_JOB_TIMEOUT (seconds `selftest` waits for a job,
# default 120).
set -euo pipefail

START_TIMEOUT=${SLURM_START_TIMEOUT:-60}
JOB_TIMEOUT=${SLURM_JOB_TIMEOUT:-120}

# Messages go to stderr: stdout of `start` is only the export line.
say() { echo "cluster.sh: $*" >&2; }
die() { say "$*"; exit 1; }

usage() {
  echo "usage: $0 start|stop|selftest DIR" >&2
  exit 2
}

# Paths under DIR, set by set_paths.
set_paths() {
  DIR=$(cd "$1" && pwd -P)
  CONF=$DIR/slurm.conf
  MUNGE_DIR=$DIR/munge        # key, socket, seed
  STATE_DIR=$DIR/ctld         # StateSaveLocation
  SPOOL_DIR=$DIR/slurmd       # SlurmdSpoolDir
  LOG_DIR=$DIR/log
  RUN_DIR=$DIR/run            # pid files
  TMP_DIR=$DIR/tmp            # TmpFS
  MUNGE_KEY=$MUNGE_DIR/munge.key
  MUNGE_SOCKET=$MUNGE_DIR/munge.socket
  MUNGED_PID=$RUN_DIR/munged.pid
  SLURMCTLD_PID=$RUN_DIR/slurmctld.pid
  SLURMD_PID=$RUN_DIR/slurmd.pid
  MUNGED_LOG=$LOG_DIR/munged.log
  SLURMCTLD_LOG=$LOG_DIR/slurmctld.log
  SLURMD_LOG=$LOG_DIR/slurmd.log
  NODE=$(hostname -s)
}

# True if process $1 is the program $2 started for this DIR (its command
# line names a path under DIR): a pid file left by a killed run may name a
# pid that is now another process.
is_ours() {
  local pid=$1 prog=$2
  [[ -n $pid && -d /proc/$pid ]] || return 1
  local comm=""
  read -r comm 2>/dev/null <"/proc/$pid/comm" || return 1
  [[ $comm == "$prog" ]] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qF "$DIR/"
}

# The pid in pid file $1 if that process is alive and is our program $2.
live_pid() {
  local pid
  [[ -s $1 ]] || return 1
  pid=$(tr -dc '0-9' <"$1")
  is_ours "$pid" "$2" || return 1
  echo "$pid"
}

# The pids of program $2 started for this DIR: the one of pid file $1, and
# any other found in /proc (a run killed before it wrote, or after it lost,
# its pid files).
our_pids() {
  local p
  {
    live_pid "$1" "$2" || true  # no pid file, or a stale one: the /proc scan below still finds it
    for p in /proc/[0-9]*; do
      p=${p#/proc/}
      if is_ours "$p" "$2"; then echo "$p"; fi
    done
  } | sort -u
}

# Stop processes $@: SIGTERM, up to 20 s for them to exit, then SIGKILL.
# Never fails.
stop_pids() {
  local pid i alive=""
  (($# > 0)) || return 0
  kill -TERM "$@" 2>/dev/null || true  # some may have exited already; the loop below checks who is left
  for ((i = 0; i < 200; i++)); do
    alive=""
    for pid in "$@"; do
      if [[ -d /proc/$pid ]]; then alive+=" $pid"; fi
    done
    [[ -n $alive ]] || return 0
    sleep 0.1
  done
  for pid in $alive; do
    say "pid $pid ($(cat "/proc/$pid/comm" 2>/dev/null)) did not exit on SIGTERM; killing it"
    kill -KILL "$pid" 2>/dev/null || true  # it may exit between the check and the kill
  done
}

# True if something listens on TCP port $1.
port_busy() {
  [[ -n $(ss -Htln "sport = :$1" 2>/dev/null) ]]
}

# Print the last lines of each daemon log (to stderr), for a failed start.
log_tails() {
  local f
  for f in "$MUNGED_LOG" "$SLURMCTLD_LOG" "$SLURMD_LOG"; do
    [[ -s $f ]] || continue
    echo "---- last lines of $f" >&2
    tail -n 25 "$f" >&2
  done
}

# The hardware part of the node line, as slurmd sees this machine:
# "CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1
# RealMemory=24105". slurmd drains a node configured with more than it has.
node_hardware() {
  local line
  line=$(env -u SLURM_CONF slurmd -C 2>/dev/null | grep '^NodeName=' | head -n 1)
  [[ -n $line ]] || die "slurmd -C printed no node line"
  # Drop NodeName= (set from hostname -s) and anything that is not hardware.
  tr ' ' '\n' <<<"$line" |
    grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' |
    tr '\n' ' '
}

# The MPI plugin of srun: pmix when Slurm has it (Debian's does: pmix_v4),
# so that srun starts Open MPI programs directly; none otherwise.
mpi_default() {
  local d
  for d in /usr/lib/*/slurm-wlm /usr/lib/slurm-wlm /usr/lib64/slurm /usr/lib/slurm; do
    [[ -e $d/mpi_pmix.so ]] && { echo pmix; return; }
  done
  echo none
}

write_conf() {
  local ctld_port=$1 slurmd_port=$2 hardware
  hardware=$(node_hardware)
  cat >"$CONF" <<EOF
# Written by tests/slurm/cluster.sh; a one-node cluster for CI.
ClusterName=mnavci
# Everything goes over the loopback address: no name service is needed.
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
# The CI runs as root; the daemons run as the user who starts them.
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
# munged runs with its socket under DIR; every Slurm program that reads this
# file (daemons, sbatch, srun, ...) talks to it there.
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$STATE_DIR
SlurmdSpoolDir=$SPOOL_DIR
SlurmctldPidFile=$SLURMCTLD_PID
SlurmdPidFile=$SLURMD_PID
SlurmctldLogFile=$SLURMCTLD_LOG
SlurmdLogFile=$SLURMD_LOG
# Scratch of the pmix plugin (and the node's TmpDisk), instead of /tmp.
TmpFS=$TMP_DIR
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups (a container may not allow them): processes are tracked by
# their parent ids, and tasks are not bound to cores.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=$(mpi_default)
# No mail is sent (slurmctld logs an error for a missing /usr/bin/mail).
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# A node that was down comes back as soon as slurmd registers.
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$NODE NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
}

# Start munged with every path under DIR.
start_munged() {
  if [[ ! -s $MUNGE_KEY ]]; then
    (umask 077 && head -c 1024 /dev/urandom >"$MUNGE_KEY")
  fi
  # munged refuses a key readable by others.
  chmod 0400 "$MUNGE_KEY"
  # munged wants the socket's directory and each one above it searchable by
  # everyone; DIR's parents may not be (mktemp -d, /root). --force makes that
  # check a warning: all the clients here run as the same user as munged.
  munged --force \
    --key-file="$MUNGE_KEY" \
    --socket="$MUNGE_SOCKET" \
    --pid-file="$MUNGED_PID" \
    --log-file="$MUNGED_LOG" \
    --seed-file="$MUNGE_DIR/munged.seed" \
    </dev/null >>"$MUNGED_LOG" 2>&1 ||
    { log_tails; die "munged did not start"; }
  # Check that a credential made through the socket decodes.
  local i
  for ((i = 0; i < 50; i++)); do
    if munge -S "$MUNGE_SOCKET" -n 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
      return 0
    fi
    sleep 0.1
  done
  log_tails
  die "munged does not answer on $MUNGE_SOCKET"
}

cmd_stop() {
  if [[ ! -d $1 ]]; then
    say "no directory $1: nothing to stop"
    return 0
  fi
  set_paths "$1"
  export SLURM_CONF=$CONF
  # Cancel what is still queued or running, so that no job's processes
  # outlive the cluster (slurmd leaves its steps running when it exits).
  if live_pid "$SLURMCTLD_PID" slurmctld >/dev/null; then
    timeout 10 scancel --user="$(id -un)" 2>/dev/null || true  # no jobs left is fine; leftovers are killed below
    local i
    for ((i = 0; i < 20; i++)); do
      [[ -z $(timeout 5 squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.5
    done
  fi
  # The three daemons are stopped together: each takes a second or two to
  # exit, and none needs another one to shut down.
  # shellcheck disable=SC2046 # one pid per word
  stop_pids $(our_pids "$SLURMD_PID" slurmd) \
    $(our_pids "$SLURMCTLD_PID" slurmctld) \
    $(our_pids "$MUNGED_PID" munged)
  rm -f "$SLURMD_PID" "$SLURMCTLD_PID" "$MUNGED_PID"
  say "stopped the cluster in $DIR"
}

cmd_start() {
  mkdir -p "$1"
  set_paths "$1"
  # The job step daemons listen on Unix sockets in SlurmdSpoolDir, named
  # NODE_JOBID.STEPID (4294967291 for the batch step) and
  # stepd.slurm.pmix.JOBID.STEPID, and a socket's path has at most 107
  # characters: a DIR too long makes every job hang at launch. Allow job ids
  # of 7 digits and step ids of 3.
  local name=$((${#NODE} + 19)) longest
  ((name > 28)) || name=28
  longest=$((${#SPOOL_DIR} + 1 + name))
  ((longest <= 107)) ||
    die "DIR is too long: Slurm's sockets under $SPOOL_DIR would have $longest characters (at most 107); use a shorter DIR"
  # Leftovers of an earlier run in this DIR (daemons still up, stale pid
  # files, job state of a killed run) are cleared first.
  cmd_stop "$DIR" 2>/dev/null
  rm -rf "$STATE_DIR" "$SPOOL_DIR" "$TMP_DIR"
  mkdir -p "$MUNGE_DIR" "$STATE_DIR" "$SPOOL_DIR" "$LOG_DIR" "$RUN_DIR" "$TMP_DIR"
  # munged rejects directories that others can write to.
  chmod 0755 "$DIR" "$MUNGE_DIR" "$LOG_DIR" "$RUN_DIR"
  : >"$MUNGED_LOG"
  : >"$SLURMCTLD_LOG"
  : >"$SLURMD_LOG"

  # Two free ports, 16817/16818 unless taken (a system Slurm uses 6817/6818,
  # another cluster started by this script may hold the default pair).
  local ctld_port=16817
  while port_busy "$ctld_port" || port_busy $((ctld_port + 1)); do
    ctld_port=$((ctld_port + 2))
    ((ctld_port < 16900)) || die "no free port pair between 16817 and 16900"
  done
  write_conf "$ctld_port" $((ctld_port + 1))

  export SLURM_CONF=$CONF
  start_munged
  # Both daemons fork into the background and write their pid files; their
  # stdio is detached so that $(cluster.sh start DIR) returns.
  slurmctld -f "$CONF" </dev/null >>"$SLURMCTLD_LOG" 2>&1 ||
    { log_tails; cmd_stop "$DIR" 2>/dev/null; die "slurmctld did not start"; }
  slurmd -f "$CONF" -N "$NODE" </dev/null >>"$SLURMD_LOG" 2>&1 ||
    { log_tails; cmd_stop "$DIR" 2>/dev/null; die "slurmd did not start"; }

  # Wait for the node to register and be idle.
  local state="" deadline=$((SECONDS + START_TIMEOUT))
  while ((SECONDS < deadline)); do
    state=$(timeout 10 sinfo -h -N -n "$NODE" -o %t 2>/dev/null | head -n 1) || state=""
    [[ $state == idle ]] && break
    # A daemon that died will not come back: no need to wait further.
    live_pid "$SLURMCTLD_PID" slurmctld >/dev/null || { state="slurmctld exited"; break; }
    [[ -s $SLURMD_PID ]] && ! live_pid "$SLURMD_PID" slurmd >/dev/null && { state="slurmd exited"; break; }
    sleep 0.5
  done
  if [[ $state != idle ]]; then
    log_tails
    cmd_stop "$DIR" 2>/dev/null
    die "node $NODE is not idle after ${START_TIMEOUT}s (state: ${state:-no answer from slurmctld}); logs in $LOG_DIR"
  fi
  say "node $NODE idle (slurmctld port $ctld_port, slurmd port $((ctld_port + 1))); config $CONF"
  echo "export SLURM_CONF=$CONF"
}

# Fail the selftest unless file $1 has $2 lines matching the regex $3.
expect_lines() {
  local n
  n=$(grep -cxE "$3" "$1" || true)  # grep -c exits 1 on no match; the count (0) is what is checked
  ((n == $2)) || die "selftest: expected $2 lines '$3' in $1, found $n"
}

cmd_selftest() {
  mkdir -p "$1"
  set_paths "$1"
  local t0=$SECONDS env_line hello="" mpi
  mpi=$(mpi_default)

  # A real MPI program (MPI_Init and one Allreduce over the ranks), to check
  # that Open MPI starts under the allocation, when its compiler is here.
  if command -v mpicc >/dev/null; then
    cat >"$DIR/mpi_hello.c" <<'EOF'
#include <mpi.h>
#include <stdio.h>
int main(int argc, char **argv) {
  int rank, size, sum;
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Allreduce(&rank, &sum, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  printf("rank %d of %d, sum of ranks %d\n", rank, size, sum);
  MPI_Finalize();
  return 0;
}
EOF
    mpicc -o "$DIR/mpi_hello" "$DIR/mpi_hello.c" || die "selftest: mpicc failed"
    hello=yes
  else
    say "selftest: no mpicc (libopenmpi-dev): the MPI program is left out"
  fi

  env_line=$(cmd_start "$DIR") || exit 1
  eval "$env_line"
  # The daemons are stopped however the selftest ends.
  trap 'cmd_stop "$DIR"' EXIT
  trap 'exit 1' INT TERM HUP

  # The job: two tasks started by srun, two processes started by Open MPI's
  # mpirun inside the same allocation, then the MPI program started by
  # mpirun and (with the pmix plugin) by srun directly.
  local job=$DIR/selftest.sbatch out=$DIR/selftest.out
  {
    cat <<'EOF'
#!/bin/bash
#SBATCH --job-name=selftest
#SBATCH --nodes=1
#SBATCH --ntasks=2
#SBATCH --time=2
set -euo pipefail
srun -n 2 hostname | sed 's/^/srun: /'
mpirun --allow-run-as-root --oversubscribe -np 2 hostname | sed 's/^/mpirun: /'
EOF
    if [[ -n $hello ]]; then
      echo "mpirun --allow-run-as-root --oversubscribe -np 2 ./mpi_hello | sed 's/^/mpirun mpi: /'"
      if [[ $mpi == pmix ]]; then
        echo "srun -n 2 ./mpi_hello | sed 's/^/srun mpi: /'"
      fi
    fi
    echo 'echo "selftest job done"'
  } >"$job"
  rm -f "$out"
  local rc=0
  timeout "$JOB_TIMEOUT" sbatch --wait --parsable -D "$DIR" -o "$out" "$job" >/dev/null || rc=$?
  [[ -f $out ]] && sed 's/^/  job output: /' "$out" >&2
  ((rc == 0)) || die "selftest: the job failed (sbatch --wait exit code $rc)"
  expect_lines "$out" 2 "srun: $NODE"
  expect_lines "$out" 2 "mpirun: $NODE"
  if [[ -n $hello ]]; then
    expect_lines "$out" 2 "mpirun mpi: rank [01] of 2, sum of ranks 1"
    if [[ $mpi == pmix ]]; then
      expect_lines "$out" 2 "srun mpi: rank [01] of 2, sum of ranks 1"
    fi
  fi
  expect_lines "$out" 1 "selftest job done"

  # sbatch --wait must also hand back a failing job's exit code: that is
  # what makes a failed batch script fail CI.
  rc=0
  timeout "$JOB_TIMEOUT" sbatch --wait --parsable -D "$DIR" -o "$DIR/selftest-fail.out" \
    --wrap 'exit 3' >/dev/null || rc=$?
  ((rc == 3)) || die "selftest: a job that exits 3 gave sbatch --wait exit code $rc"

  cmd_stop "$DIR"
  trap - EXIT
  say "selftest passed in $((SECONDS - t0))s"
}

(($# == 2)) || usage
case $1 in
  start) cmd_start "$2" ;;
  stop) cmd_stop "$2" ;;
  selftest) cmd_selftest "$2" ;;
  *) usage ;;
esac
