#!/usr/bin/env bats
# lint_paths.bats - two checkers of make lint on small trees made here:
#  - tests/lint/check_paths.py: every src/ path named in a Markdown file or
#    in a comment of src/ exists (brace lists expanded, globs and string
#    literals skipped), each stale one named with its file and line;
#  - tests/lint/check_map.py: every file under tests/ has a row in
#    tests/MAP.md, every path in a row exists, no file has two rows.
load helper

PATHS="$ROOT/tests/lint/check_paths.py"
MAP="$ROOT/tests/lint/check_map.py"

# tree: src/core/a.{h,c}, docs/X.md naming them.
tree() {
    mkdir -p "$T/src/core" "$T/docs"
    printf '/* a.h - see src/core/a.c */\nint a(void);\n' > "$T/src/core/a.h"
    printf '// a.c, beside src/core/a.h\nconst char *s = "src/old.c";\n' > "$T/src/core/a.c"
    printf 'The model: `src/core/a.{h,c}`, every `src/*/*.c`; SUMO'"'"'s `foreign/x.cpp`.\n' \
        > "$T/docs/X.md"
}

@test "paths: a tree whose paths all exist passes (braces expanded, globs and strings skipped)" {
    tree
    cd "$T"
    run "$PYTHON" "$PATHS" docs/X.md src
    assert_success
    assert_output "check_paths: 4 src/ paths in 3 files, all there"
}

@test "paths: a stale path in a doc and in a comment is named with its line" {
    tree
    printf 'one\nsee `src/x.c` and src/core/{a,b}.h.\n' > "$T/docs/Y.md"
    printf '/* a.h\n * (src/old/a.h) */\n' > "$T/src/core/a.h"
    cd "$T"
    run "$PYTHON" "$PATHS" docs/X.md docs/Y.md src
    assert_failure 1
    assert_line "docs/Y.md:2: src/x.c does not exist"
    assert_line "docs/Y.md:2: src/core/b.h does not exist"
    assert_line "src/core/a.h:2: src/old/a.h does not exist"
    refute_line --partial "src/core/a.h does not exist"
    refute_line --partial "src/old.c"
}

# maptree: tests/{test_a.c,b.bats,fuzz/corpus/x/1} and a map of them.
maptree() {
    mkdir -p "$T/tests/fuzz/corpus/x" "$T/src/core"
    touch "$T/tests/test_a.c" "$T/tests/b.bats" "$T/tests/fuzz/corpus/x/1" "$T/src/core/a.c"
    cat > "$T/tests/MAP.md" << 'M'
| test | tests |
|---|---|
| `tests/test_a.c` | `src/core/a.c` |
| `tests/b.bats` | the command line |
| `tests/fuzz/corpus/` | seeds |
| `tests/MAP.md` | this map |
M
}

@test "map: every test file in a row, every path there: passes" {
    maptree
    run "$PYTHON" "$MAP" --root "$T"
    assert_success
    assert_output "check_map: 4 test files, each in $T/tests/MAP.md, every path there"
}

@test "map: a test file without a row, a stale path and a second row are each named" {
    maptree
    touch "$T/tests/test_new.c"
    printf '| `tests/b.bats` | `src/core/gone.c` |\n' >> "$T/tests/MAP.md"
    run "$PYTHON" "$MAP" --root "$T"
    assert_failure 1
    assert_line "tests/test_new.c: not in $T/tests/MAP.md (add a row: the module it tests)"
    assert_line "$T/tests/MAP.md:7: tests/b.bats has a row already (line 4)"
    assert_line "$T/tests/MAP.md:7: src/core/gone.c does not exist"
    refute_line --partial "test_a.c"
}

@test "the repository's own docs, comments and map pass" {
    run "$PYTHON" "$PATHS" docs/*.md README.md src
    assert_success
    run "$PYTHON" "$MAP"
    assert_success
}
