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
