# helper.bash - what the bats tests share: bats-support and bats-assert,
# $CAVSIM and the repository root.  Each test file starts with
#   load helper
# A helper or command that is not found fails the test that calls it
# (bats runs every test with errexit), so no check can be skipped silently.
bats_load_library bats-support
bats_load_library bats-assert

ROOT=$(cd "$BATS_TEST_DIRNAME/.." && pwd)
CAVSIM=${CAVSIM:-$ROOT/build/cavsim}
PYTHON=${PYTHON:-/usr/bin/python3}
cd "$ROOT"

# A scratch directory per test, removed by bats afterwards.
T=$BATS_TEST_TMPDIR
