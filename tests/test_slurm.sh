#!/bin/sh
# test_slurm.sh - cluster/slurm/ on a live one-node Slurm: brings up a
# private Slurm on localhost (munged with its own key and socket, slurmctld
# and slurmd from a generated slurm.conf on private ports, no cgroups, all
# state under $T), submits with cluster/slurm/submit.sh the array of a
# small CTM sweep (3 tasks) and of a 2-task SUMO sweep, each with its
# dependent merge, waits, and compares each merged file with a direct
# `cavsim sweep` of the same scenario (rows sorted, every column but
# wall_s).  Every daemon started here is stopped by its pid at exit.
# If the daemons cannot run here (no slurm-wlm/munge, or slurmd does not
# come up), the test fails and says why: it is never skipped silently.
cd "$(dirname "$0")/.." || exit 1
. tests/lib.sh slurm
ROOT=$(pwd)
D=$T/slurm
mkdir -p "$D/state" "$D/spool" "$D/out" || exit 1
pids=""
stop_daemons() {
    for p in $pids; do kill "$p" 2> /dev/null; done
    for p in $pids; do # at most 10 s each, then for sure
        i=0
        while kill -0 "$p" 2> /dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
        kill -9 "$p" 2> /dev/null
    done
    pids=""
}
trap 'stop_daemons; rm -rf "$T"' EXIT
trap 'exit 1' INT TERM HUP
die() { # die REASON: fail loudly with the daemons' logs
    bad "$1"
    for f in "$D"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done
    echo "1 check(s) failed (the Slurm test could not run: $1)"
    exit 1
}
for prog in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
    command -v "$prog" > /dev/null 2>&1 ||
        PATH=$PATH:/usr/sbin:/sbin command -v "$prog" > /dev/null 2>&1 ||
        die "$prog not found: install slurm-wlm and munge (.ci/packages.txt)"
done
PATH=$PATH:/usr/sbin:/sbin

# ---- munge: its own key and socket ----
dd if=/dev/urandom of="$D/munge.key" bs=1024 count=1 2> /dev/null
chmod 400 "$D/munge.key"
munged -F --force --key-file="$D/munge.key" --socket="$D/munge.sock" \
    --pid-file="$D/munged.pid" --log-file="$D/munged.log" --seed-file="$D/munge.seed" \
    > "$D/munged.out" 2>&1 &
pids="$pids $!"
i=0
while [ ! -S "$D/munge.sock" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
[ -S "$D/munge.sock" ] || die "munged did not start ($(cat "$D/munged.out"))"

# ---- slurm.conf: one node, private ports, no cgroups ----
host=$(hostname -s)
port=$((20000 + $$ % 20000))
user=$(id -un)
cat > "$D/slurm.conf" << CONF
ClusterName=cavsimtest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$D/munge.sock
CredType=cred/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$D/slurm.conf"
slurmctld -D -i > "$D/slurmctld.out" 2>&1 &
pids="$pids $!"
slurmd -D > "$D/slurmd.out" 2>&1 &
pids="$pids $!"
i=0
state=""
while [ $i -lt 300 ]; do # 30 s at most
    state=$(sinfo -h -o %T 2> /dev/null | head -n 1)
    [ "$state" = idle ] && break
    sleep 0.1; i=$((i + 1))
done
[ "$state" = idle ] || die "the one-node Slurm did not come up (node state '$state'): slurmd or slurmctld cannot run here"
ok "private Slurm up on $host, ports $port/$((port + 1))"

wait_job() { # wait_job ID: until it left the queue (90 s at most)
    i=0
    while [ $i -lt 900 ]; do
        [ -z "$(squeue -h -j "$1" 2> /dev/null)" ] && return 0
        sleep 0.1; i=$((i + 1))
    done
    return 1
}
nowall() { # rows without the last column (wall_s), sorted
    tail -n +2 "$1" | sed 's/,[^,]*$//' | sort
}
submit() { # submit NAME M SWEEP-OPTIONS...: from another directory, with a relative OUTDIR
    job=$1 m=$2
    shift 2
    (cd "$D" && "$ROOT/cluster/slurm/submit.sh" "$ROOT/scenarios/short.ini" "out/$job" "$m" \
        "$@") > "$D/$job.submit" 2>&1
}

# ---- a CTM sweep in 3 tasks; a SUMO sweep in 2 ----
submit ctm 3 --set sweep.gap_km=0.5,1 --runs 2
check "CTM array and merge submitted" grep -q "^sweep array" "$D/ctm.submit"
SUMO_OPTS="--plant sumo --set road_km=5 --runs 2 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set sweep.cases=none,adaptive"
# shellcheck disable=SC2086
submit sumo 2 $SUMO_OPTS
check "SUMO array and merge submitted" grep -q "^sweep array" "$D/sumo.submit"
# the direct sweeps, meanwhile
"$CAVSIM" sweep scenarios/short.ini --set sweep.gap_km=0.5,1 --runs 2 --jobs 1 --quiet \
    --out "$T/ctm_direct.csv"
# shellcheck disable=SC2086
"$CAVSIM" sweep scenarios/short.ini $SUMO_OPTS --jobs 1 --quiet --out "$T/sumo_direct.csv"
for pl in ctm sumo; do
    merge=$(sed -n 's/.*, merge \([0-9]*\) .*/\1/p' "$D/$pl.submit")
    check "$pl: the merge job finished" wait_job "${merge:-none}"
    check "$pl: the merged file exists" [ -s "$D/out/$pl/all.csv" ]
    check "$pl: the merge log says nothing was missing" \
        grep -q "(0 run now," "$D/out/$pl/logs/merge.log"
    check "$pl: one log per array task" \
        [ "$(ls "$D/out/$pl/logs" | grep -c '^sweep_')" -eq "$([ $pl = ctm ] && echo 3 || echo 2)" ]
    nowall "$D/out/$pl/all.csv" > "$T/$pl.slurm"
    nowall "$T/${pl}_direct.csv" > "$T/$pl.direct"
    check "$pl: merged Slurm array = direct sweep (sorted, all but wall_s)" \
        cmp -s "$T/$pl.slurm" "$T/$pl.direct"
done
# the expected row counts from the grids: CTM 2 G x 2 p_p x 2 runs x 5 cases,
# SUMO 1 x 1 x 2 runs x 2 cases
check "ctm: 40 rows" [ "$(wc -l < "$T/ctm.slurm")" -eq 40 ]
check "sumo: 4 rows" [ "$(wc -l < "$T/sumo.slurm")" -eq 4 ]
started=$pids
stop_daemons
alive=0
for p in $started; do kill -0 "$p" 2> /dev/null && alive=1; done
check "every daemon started here is stopped" [ $alive -eq 0 ]
finish slurm
