# lib.sh - what the shell tests share (sourced from the repository root):
# $CAVSIM, a temporary directory $T removed at exit, and check/ok/bad that
# count failures for finish.  Usage: . tests/lib.sh NAME
CAVSIM=${CAVSIM:-build/cavsim}
T=$(mktemp -d "${TMPDIR:-/tmp}/cavsim-$1.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   - $1"; }
bad() { echo "FAIL - $1"; fails=$((fails + 1)); }
check() { # check NAME COMMAND...: pass if the command succeeds
    name=$1; shift
    if "$@"; then ok "$name"; else bad "$name"; fi
}
finish() { # finish WHAT: the summary line and the exit status
    if [ $fails -ne 0 ]; then echo "$fails check(s) failed"; exit 1; fi
    echo "all $1 checks passed"
}
