#!/bin/sh
# Run every test program given on the command line, then the bats files
# (tests/*.bats, TAP output).  Exit non-zero if any failed.
fail=0
for t in "$@"; do
    echo "== $t"
    "$t" || { echo "FAILED: $t"; fail=1; }
done
set -- tests/*.bats
if [ -e "$1" ]; then
    echo "== bats $*"
    bats --formatter tap "$@" || { echo "FAILED: bats"; fail=1; }
else
    echo "FAILED: no tests/*.bats"
    fail=1
fi
if [ $fail -ne 0 ]; then echo "SOME TESTS FAILED"; exit 1; fi
echo "ALL TESTS PASSED"
