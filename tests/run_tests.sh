#!/bin/sh
# Run every test program given on the command line, then the bats files
# (tests/*.bats, TAP output).  Exit non-zero if any failed.
fail=0
for t in "$@"; do
    echo "== $t"
    "$t" || { echo "FAILED: $t"; fail=1; }
done
set -- tests/*.bats
# The bats files run side by side, one per CPU (GNU parallel, which bats
# needs for --jobs; each test has its own scratch directory and SUMO ports),
# the tests of one file in order.  BATS_JOBS=1 runs them one after another.
jobs=${BATS_JOBS:-$(nproc 2> /dev/null || echo 1)}
if [ "$jobs" -gt 1 ] && ! command -v parallel > /dev/null 2>&1; then
    echo "run_tests.sh: GNU parallel not found (Debian package parallel): bats files one at a time"
    jobs=1
fi
if [ -e "$1" ]; then
    echo "== bats --jobs $jobs $*"
    if [ "$jobs" -gt 1 ]; then
        set -- --jobs "$jobs" --no-parallelize-within-files "$@"
    fi
    bats --formatter tap "$@" || { echo "FAILED: bats"; fail=1; }
else
    echo "FAILED: no tests/*.bats"
    fail=1
fi
if [ $fail -ne 0 ]; then echo "SOME TESTS FAILED"; exit 1; fi
echo "ALL TESTS PASSED"
