#!/bin/sh
# Run every test program given on the command line, the bats files
# (tests/*.bats, TAP output) and the remaining shell tests (tests/test_*.sh).
# Exit non-zero if any failed.
fail=0
for t in "$@"; do
    echo "== $t"
    "$t" || { echo "FAILED: $t"; fail=1; }
done
set -- tests/*.bats
if [ -e "$1" ]; then
    echo "== bats $*"
    bats --formatter tap "$@" || { echo "FAILED: bats"; fail=1; }
fi
for s in tests/test_*.sh; do
    [ -e "$s" ] || continue
    echo "== $s"
    sh "$s" || { echo "FAILED: $s"; fail=1; }
done
if [ $fail -ne 0 ]; then echo "SOME TESTS FAILED"; exit 1; fi
echo "ALL TESTS PASSED"
