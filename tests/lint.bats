#!/usr/bin/env bats
# lint.bats - the layer rule's checker (tests/lint/check_layers.py, run by
# make lint) on small trees made here: it passes a tree that keeps the
# rule and names the file, line and reason of each way to break it.
load helper

LINT="$ROOT/tests/lint/check_layers.py"

# tree: a src/ with util/a.h, core/b.{h,c} including util/a.h.
tree() {
    mkdir -p "$T/src/util" "$T/src/core"
    printf '#include <stdio.h>\n' > "$T/src/util/a.h"
    printf '#include "util/a.h"\n' > "$T/src/core/b.h"
    printf '#include "core/b.h"\n#include "util/a.h"\n' > "$T/src/core/b.c"
}

@test "a tree that keeps the rule passes" {
    tree
    run "$PYTHON" "$LINT" "$T/src"
    assert_success
    assert_output --partial "3 files"
}

@test "an include reaching up a layer is named with its line" {
    tree
    printf '#include <stdio.h>\n#include "core/b.h"\n' > "$T/src/util/a.h"
    run "$PYTHON" "$LINT" "$T/src"
    assert_failure 1
    assert_line "$T/src/util/a.h:2: #include \"core/b.h\" reaches up from util to core"
}

@test "an include without its layer folder is refused" {
    tree
    printf '#include "a.h"\n' > "$T/src/core/b.c"
    run "$PYTHON" "$LINT" "$T/src"
    assert_failure 1
    assert_line --partial "$T/src/core/b.c:1: #include \"a.h\" is not spelled"
}

@test "a cycle between two modules of one layer is named" {
    tree
    printf '#include "core/b.h"\n' > "$T/src/core/c.h"
    printf '#include "util/a.h"\n#include "core/c.h"\n' > "$T/src/core/b.h"
    printf '#include "core/b.h"\n#include "core/c.h"\n' > "$T/src/core/c.c"
    run "$PYTHON" "$LINT" "$T/src"
    assert_failure 1
    assert_output --partial "include cycle: core/b -> core/c -> core/b"
}

@test "a source outside a layer folder, or a folder that is no layer, is named" {
    tree
    printf 'int x;\n' > "$T/src/loose.c"
    mkdir "$T/src/misc" && printf 'int y;\n' > "$T/src/misc/m.c"
    run "$PYTHON" "$LINT" "$T/src"
    assert_failure 1
    assert_line --partial "$T/src/loose.c:0: not in a layer folder"
    assert_line --partial "$T/src/misc/m.c:0: not in a layer folder"
}

@test "an include of a file that does not exist is named" {
    tree
    printf '#include "util/gone.h"\n' >> "$T/src/core/b.c"
    run "$PYTHON" "$LINT" "$T/src"
    assert_failure 1
    assert_line "$T/src/core/b.c:3: #include \"util/gone.h\": no such file"
}

# contracts: the registry's table and a small src/ beside it.
contracts() {
    mkdir -p "$T/src/plant" "$T/src/control"
    printf 'static const struct plant_kind kinds[] = {\n    {"ctm", NULL},\n    {"sumo", "SUMO"},\n};\n' \
        > "$T/src/plant/plant_registry.c"
    printf 'int f(const char *p) { return strcmp(p, "sumo") == 0; }\n' > "$T/src/plant/x.c"
    printf 'int g(void) { return 1; }\n' > "$T/src/control/c.c"
}
CONTRACTS="$ROOT/tests/lint/check_contracts.py"

@test "contracts: a tree that keeps them passes (a plant name compared inside src/plant is fine)" {
    contracts
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_success
    assert_output --partial "no plant name (ctm, sumo) compared outside src/plant/"
}

@test "contracts: a plant's name compared outside src/plant is named with its line" {
    contracts
    printf 'int g(const char *p)\n{\n    return strcmp(p, "ctm") == 0;\n}\n' > "$T/src/control/c.c"
    printf 'bool s(const char *n) { return n && *n; }\nbool t(const char *n) { return !strcmp("sumo", n); }\n' \
        > "$T/src/control/d.h"
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_failure 1
    assert_line --partial "$T/src/control/c.c:3: a plant's name compared outside src/plant/"
    assert_line --partial "$T/src/control/d.h:2: a plant's name compared outside src/plant/"
}

@test "contracts: a line marked 'lint: plant name' passes; a name not compared passes" {
    contracts
    printf 'int g(const char *p) { return strcmp(p, "ctm") == 0; /* lint: plant name */ }\nconst char *h = "sumo";\n' \
        > "$T/src/control/c.c"
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_success
}

@test "contracts: a .c over 700 lines is named; a marked table of data is not counted" {
    contracts
    for i in $(seq 701); do echo "int v$i;"; done > "$T/src/control/big.c"
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_failure 1
    assert_line --partial "$T/src/control/big.c:701: 701 lines, over 700"
    { echo "/* lint: data table begin */"; for i in $(seq 100); do echo "int t$i;"; done
      echo "/* lint: data table end */"; for i in $(seq 690); do echo "int v$i;"; done; } \
        > "$T/src/control/big.c"
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_success
    for i in $(seq 701); do echo "int v$i;"; done > "$T/src/control/big.h" # headers are not counted
    run "$PYTHON" "$CONTRACTS" "$T/src"
    assert_success
}
