#!/bin/sh
# Run every test program given on the command line, then the bats files
# (tests/*.bats, TAP output).  Exit non-zero if any failed.
#
# Both run side by side, one per CPU, with GNU parallel (which bats needs
# for --jobs); TEST_JOBS=1 (or BATS_JOBS=1, its older name) runs everything
# one after another.  A test program's output (stdout and stderr together)
# is printed whole, in the order given, under "== PROGRAM", and a failing
# one adds "FAILED: PROGRAM".  Each phase ends with its wall time.
fail=0
jobs=${TEST_JOBS:-${BATS_JOBS:-$(nproc 2> /dev/null || echo 1)}}
if [ "$jobs" -gt 1 ] && ! command -v parallel > /dev/null 2>&1; then
    echo "run_tests.sh: GNU parallel not found (Debian package parallel): one test at a time"
    jobs=1
fi
start=$(date +%s)
if [ "$jobs" -gt 1 ]; then
    # --keep-order: each program's block when it and those before it are done
    parallel --will-cite --keep-order --jobs "$jobs" \
        'echo "== {}"; {} 2>&1 || { echo "FAILED: {}"; exit 1; }' ::: "$@" || fail=1
else
    for t in "$@"; do
        echo "== $t"
        "$t" || { echo "FAILED: $t"; fail=1; }
    done
fi
echo "== $# test programs: $(($(date +%s) - start)) s"

# The bats files, the slowest first (their times: docs/SPEED.md, "make
# test"), so that the two jobs end together instead of one running a slow
# file alone at the end; the others in name order.  Each test has its own
# scratch directory and SUMO ports, the tests of one file run in order.
slow="analysis corridor_sumo sumo_faults sumo_gui sweep_variants trust sumo_cli bad_input vsl
      ring calibrate_corridor cli_resume batch_faults slurm batch"
set --
for s in $slow; do
    [ -e "tests/$s.bats" ] && set -- "$@" "tests/$s.bats"
done
for f in tests/*.bats; do
    case " $(echo $slow) " in
    *" $(basename "$f" .bats) "*) ;;
    *) [ -e "$f" ] && set -- "$@" "$f" ;;
    esac
done
if [ -e "$1" ]; then
    echo "== bats --jobs $jobs $*"
    start=$(date +%s)
    if [ "$jobs" -gt 1 ]; then
        set -- --jobs "$jobs" --no-parallelize-within-files "$@"
    fi
    bats --formatter tap --timing "$@" || { echo "FAILED: bats"; fail=1; }
    echo "== bats: $(($(date +%s) - start)) s"
else
    echo "FAILED: no tests/*.bats"
    fail=1
fi
if [ $fail -ne 0 ]; then echo "SOME TESTS FAILED"; exit 1; fi
echo "ALL TESTS PASSED"
