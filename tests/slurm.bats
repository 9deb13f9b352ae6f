#!/usr/bin/env bats
# slurm.bats - cluster/slurm/ on a live one-node Slurm: brings up a private
# Slurm on localhost (munged with its own key and socket, slurmctld and
# slurmd from a generated slurm.conf on private ports, no cgroups, all state
# under the test's directory), submits with cluster/slurm/submit.sh the
# array of a small CTM sweep (3 tasks) and of a 2-task SUMO sweep, each with
# its dependent merge, waits, and compares each merged file with a direct
# `cavsim sweep` of the same scenario (rows sorted, every column but wall_s).
# Every daemon started here is stopped by its pid (teardown_file at the
# latest).  If the daemons cannot run here (no slurm-wlm/munge, or slurmd
# does not come up), the tests fail and say why: never skipped silently.
load helper

PATH=$PATH:/usr/sbin:/sbin
D=${BATS_FILE_TMPDIR:-$T}/slurm
export SLURM_CONF=$D/slurm.conf
SUMO_OPTS="--plant sumo --set road_km=5 --runs 2 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set sweep.cases=none,adaptive"

stop_daemons() { # the pids in $D/pids: TERM, at most 10 s each, then KILL
    [ -f "$D/pids" ] || return 0
    local p i
    for p in $(cat "$D/pids"); do kill "$p" 2> /dev/null || true; done
    for p in $(cat "$D/pids"); do
        i=0
        while kill -0 "$p" 2> /dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
        kill -9 "$p" 2> /dev/null || true
    done
    mv "$D/pids" "$D/pids.stopped"
}

# why: the daemons' logs, for a failure
logs() {
    for f in "$D"/*.log "$D"/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done
}

start_slurm() {
    local prog
    for prog in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
        command -v "$prog" > /dev/null ||
            { echo "$prog not found: install slurm-wlm and munge (.ci/packages.txt)" > "$D/why"; return 1; }
    done
    # ---- munge: its own key and socket ----
    dd if=/dev/urandom of="$D/munge.key" bs=1024 count=1 2> /dev/null
    chmod 400 "$D/munge.key"
    munged -F --force --key-file="$D/munge.key" --socket="$D/munge.sock" \
        --pid-file="$D/munged.pid" --log-file="$D/munged.log" --seed-file="$D/munge.seed" \
        > "$D/munged.out" 2>&1 &
    echo $! >> "$D/pids"
    local i=0
    while [ ! -S "$D/munge.sock" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    [ -S "$D/munge.sock" ] || { echo "munged did not start" > "$D/why"; return 1; }
    # ---- slurm.conf: one node, private ports, no cgroups ----
    local host port user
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
    slurmctld -D -i > "$D/slurmctld.out" 2>&1 &
    echo $! >> "$D/pids"
    slurmd -D > "$D/slurmd.out" 2>&1 &
    echo $! >> "$D/pids"
    local state=""
    i=0
    while [ $i -lt 300 ]; do # 30 s at most
        state=$(sinfo -h -o %T 2> /dev/null | head -n 1)
        [ "$state" = idle ] && break
        sleep 0.1
        i=$((i + 1))
    done
    [ "$state" = idle ] ||
        { echo "the one-node Slurm did not come up (node state '$state')" > "$D/why"; return 1; }
    echo "$host $port" > "$D/up"
}

submit() { # submit NAME M SWEEP-OPTIONS...: from another directory, with a relative OUTDIR
    local job=$1 m=$2
    shift 2
    (cd "$D" && "$ROOT/cluster/slurm/submit.sh" "$ROOT/scenarios/short.ini" "out/$job" "$m" \
        "$@") > "$D/$job.submit" 2>&1
}

wait_job() { # wait_job ID: until it left the queue (90 s at most)
    local i=0
    while [ $i -lt 900 ]; do
        [ -z "$(squeue -h -j "$1" 2> /dev/null)" ] && return 0
        sleep 0.1
        i=$((i + 1))
    done
    return 1
}

setup_file() {
    load helper
    mkdir -p "$D/state" "$D/spool" "$D/out"
    start_slurm || return 0 # the first test says why
    submit ctm 3 --set sweep.gap_km=0.5,1 --runs 2
    # shellcheck disable=SC2086
    submit sumo 2 $SUMO_OPTS
    # the direct sweeps, meanwhile
    "$CAVSIM" sweep scenarios/short.ini --set sweep.gap_km=0.5,1 --runs 2 --jobs 1 --quiet \
        --out "$F/ctm_direct.csv"
    # shellcheck disable=SC2086
    "$CAVSIM" sweep scenarios/short.ini $SUMO_OPTS --jobs 1 --quiet --out "$F/sumo_direct.csv"
    local pl merge
    for pl in ctm sumo; do
        merge=$(sed -n 's/.*, merge \([0-9]*\) .*/\1/p' "$D/$pl.submit")
        if wait_job "${merge:-none}"; then touch "$D/$pl.merged"; fi
    done
}

teardown_file() {
    stop_daemons
}

@test "private Slurm up on this host, private ports" {
    [ -s "$D/up" ] || fail "$(cat "$D/why" 2> /dev/null; logs)"
}

@test "CTM array and merge submitted" {
    run grep -c "^sweep array" "$D/ctm.submit"
    assert_output 1
}

@test "SUMO array and merge submitted" {
    run grep -c "^sweep array" "$D/sumo.submit"
    assert_output 1
}

@test "ctm: the merge job finished" {
    [ -e "$D/ctm.merged" ] || fail "$(logs)"
}

@test "ctm: the merged file exists" {
    [ -s "$D/out/ctm/all.csv" ]
}

@test "ctm: the merge log says nothing was missing" {
    run grep -c "(0 run now," "$D/out/ctm/logs/merge.log"
    assert_output 1
}

@test "ctm: one log per array task" {
    run sh -c "ls '$D/out/ctm/logs' | grep -c '^sweep_'"
    assert_output 3
}

@test "ctm: merged Slurm array = direct sweep (sorted, all but wall_s)" {
    nowall "$D/out/ctm/all.csv" > "$T/slurm"
    nowall "$F/ctm_direct.csv" > "$T/direct"
    assert_same "$T/slurm" "$T/direct"
}

@test "sumo: the merge job finished" {
    [ -e "$D/sumo.merged" ] || fail "$(logs)"
}

@test "sumo: the merged file exists" {
    [ -s "$D/out/sumo/all.csv" ]
}

@test "sumo: the merge log says nothing was missing" {
    run grep -c "(0 run now," "$D/out/sumo/logs/merge.log"
    assert_output 1
}

@test "sumo: one log per array task" {
    run sh -c "ls '$D/out/sumo/logs' | grep -c '^sweep_'"
    assert_output 2
}

@test "sumo: merged Slurm array = direct sweep (sorted, all but wall_s)" {
    nowall "$D/out/sumo/all.csv" > "$T/slurm"
    nowall "$F/sumo_direct.csv" > "$T/direct"
    assert_same "$T/slurm" "$T/direct"
}

# the expected row counts from the grids: CTM 2 G x 2 p_p x 2 runs x 5 cases,
# SUMO 1 x 1 x 2 runs x 2 cases
@test "ctm: 40 rows" {
    assert_lines_count "$D/out/ctm/all.csv" 41
}

@test "sumo: 4 rows" {
    assert_lines_count "$D/out/sumo/all.csv" 5
}

@test "every daemon started here is stopped" {
    [ -s "$D/pids" ]
    stop_daemons
    for p in $(cat "$D/pids.stopped"); do
        run kill -0 "$p"
        assert_failure
    done
}
