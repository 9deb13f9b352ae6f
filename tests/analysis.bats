#!/usr/bin/env bats
# analysis.bats - the figure scripts on synthetic CSVs (analysis/test_figures.py):
# every PNG drawn at its size and not blank (the SUMO figures too, through the
# driver), bad input rejected with exit 2 and one line naming the file.  The
# script prints an "ok" line per check it passed; each @test here wants one
# of them, so a check that goes missing from the script fails here.
# PYTHON may name the interpreter (Debian's, with matplotlib and numpy).
# Then each script on its own, given bad input (a wrong argument, a missing or
# unreadable file, a malformed CSV, an incomplete run directory): exit 2 and
# one stderr line "SCRIPT: FILE: reason"; an output it cannot write: exit 1.
bats_require_minimum_version 1.5.0
load helper

setup_file() {
    load helper
    MPLBACKEND=Agg record fig "$PYTHON" analysis/test_figures.py --keep "$F/an"
}

# has_ok TEXT [N]: the script printed "ok   TEXT..." at least N times (default once).
has_ok() {
    local n
    n=$(grep -c -F -- "ok   $1" "$F/fig.out" || true)
    [ "$n" -ge "${2:-1}" ] || fail "'ok   $1' printed $n times, expected ${2:-1}"
}

@test "test_figures.py exits 0, every check passed" {
    assert_recorded_status fig 0
    run tail -1 "$F/fig.out"
    assert_output "analysis: all figure checks passed"
    run grep -c -v '^ok   ' "$F/fig.out"
    assert_output 1
}

@test "new columns read (sweep, summary, compare) and an old sweep file" {
    has_ok "new columns read (sweep, summary, compare) and an old sweep file"
}

@test "fig3_delay.png 1600x600 (by its script)" {
    has_ok "fig3_delay.png 1600x600" 1
}

@test "fig3_delay.png 1600x600 (by the driver)" {
    has_ok "fig3_delay.png 1600x600" 2
}

@test "fig_messages.png 1200x700 (by its script)" {
    has_ok "fig_messages.png 1200x700" 1
}

@test "fig_messages.png 1200x700 (by the driver)" {
    has_ok "fig_messages.png 1200x700" 2
}

@test "fig4_spacetime.png 1800x800 (by its script)" {
    has_ok "fig4_spacetime.png 1800x800" 1
}

@test "fig4_spacetime.png 1800x800 (by the driver)" {
    has_ok "fig4_spacetime.png 1800x800" 2
}

@test "fig_macro_micro.png 1600x700 (by its script)" {
    has_ok "fig_macro_micro.png 1600x700" 1
}

@test "fig_macro_micro.png 1600x700 (by the driver)" {
    has_ok "fig_macro_micro.png 1600x700" 2
}

@test "fig4_full.png 1800x800" {
    has_ok "fig4_full.png 1800x800"
}

@test "fig4_window.png 1800x800" {
    has_ok "fig4_window.png 1800x800"
}

@test "fig3_delay_old.png 1600x600" {
    has_ok "fig3_delay_old.png 1600x600"
}

@test "fig_macro_micro_sweeps.png 1600x600 (by its script)" {
    has_ok "fig_macro_micro_sweeps.png 1600x600" 1
}

@test "fig_macro_micro_sweeps.png 1600x600 (by the driver)" {
    has_ok "fig_macro_micro_sweeps.png 1600x600" 2
}

@test "bad input rejected with exit 2 and one line naming sweep_old.csv" {
    has_ok "bad input -> fig_macro_micro_sweeps.py: $F/an/sweep_old.csv: "
}

@test "bad input rejected with exit 2 and one line naming sweep.csv" {
    has_ok "bad input -> fig_macro_micro_sweeps.py: $F/an/sweep.csv: "
}

@test "fig_messages_all.png 1200x700" {
    has_ok "fig_messages_all.png 1200x700"
}

@test "fig3_delay_sumo.png 1600x600" {
    has_ok "fig3_delay_sumo.png 1600x600"
}

@test "figures.py without sweep_sumo.csv skips the SUMO figures, saying so" {
    has_ok "figures.py without sweep_sumo.csv skips the SUMO figures, saying so"
}

@test "bad input rejected with exit 2 and one line naming bad/nope.csv (1 of 2)" {
    has_ok "bad input -> fig3_delay.py: $F/an/bad/nope.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/nope.csv (2 of 2)" {
    has_ok "bad input -> fig_messages.py: $F/an/bad/nope.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/nocol.csv" {
    has_ok "bad input -> fig3_delay.py: $F/an/bad/nocol.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/nonnum.csv" {
    has_ok "bad input -> fig_messages.py: $F/an/bad/nonnum.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/empty.csv" {
    has_ok "bad input -> fig3_delay.py: $F/an/bad/empty.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/fig4/none/density.csv" {
    has_ok "bad input -> fig4_spacetime.py: $F/an/bad/fig4/none/density.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/fig4/adaptive/estimate.csv" {
    has_ok "bad input -> fig4_spacetime.py: $F/an/bad/fig4/adaptive/estimate.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/nodir" {
    has_ok "bad input -> fig4_spacetime.py: $F/an/bad/nodir: "
}

@test "bad input rejected with exit 2 and one line naming bad/compare/compare.csv" {
    has_ok "bad input -> fig_macro_micro.py: $F/an/bad/compare/compare.csv: "
}

@test "bad input rejected with exit 2 and one line naming bad/compare/sumo/none/params.ini" {
    has_ok "bad input -> fig_macro_micro.py: $F/an/bad/compare/sumo/none/params.ini: "
}

# ---- each script on bad input, run on its own ----

# refused CODE SCRIPT PREFIX ARGS...: analysis/SCRIPT.py ARGS exits CODE with
# exactly one stderr line, which starts "SCRIPT.py: PREFIX", and no traceback.
refused() {
    local code=$1 script=$2 prefix=$3
    shift 3
    run --separate-stderr "$PYTHON" "analysis/$script.py" "$@"
    [ "$status" -eq "$code" ] || fail "exit $status, expected $code; stderr: $stderr"
    [ "${#stderr_lines[@]}" -eq 1 ] || fail "expected one stderr line, got: $stderr"
    [[ "$stderr" == "$script.py: $prefix"* ]] || fail "expected '$script.py: $prefix...', got: $stderr"
}

# a sweep file with a short row in the middle (a malformed CSV)
ragged_sweep() {
    { head -3 "$F/an/sweep.csv"; echo "ctm,0.5,0.1"; tail -n +4 "$F/an/sweep.csv"; } > "$T/ragged.csv"
}

@test "fig4_spacetime.py: a run directory without summary.csv is refused, exit 2, one line" {
    cp -r "$F/an/fig4" "$T/fig4"
    rm "$T/fig4/adaptive/summary.csv"
    refused 2 fig4_spacetime "$T/fig4/adaptive: incomplete run" "$T/fig4" "$T/x.png"
    [ ! -e "$T/x.png" ]
}

@test "fig3_delay.py: a missing argument: exit 2, one line" {
    refused 2 fig3_delay "arguments: " "$F/an/sweep.csv"
}

@test "fig_messages.py: a missing argument: exit 2, one line" {
    refused 2 fig_messages "arguments: " "$F/an/sweep.csv"
}

@test "fig_channel.py: a missing argument: exit 2, one line" {
    refused 2 fig_channel "arguments: " "$F/an/sweep.csv"
}

@test "fig4_spacetime.py: a missing argument: exit 2, one line" {
    refused 2 fig4_spacetime "arguments: " "$F/an/fig4"
}

@test "fig_macro_micro.py: a missing argument: exit 2, one line" {
    refused 2 fig_macro_micro "arguments: " "$F/an/compare"
}

@test "fig_macro_micro_sweeps.py: --sumo missing: exit 2, one line" {
    refused 2 fig_macro_micro_sweeps "arguments: " "$F/an/sweep.csv" "$T/x.png"
}

@test "figures.py: an argument it does not take: exit 2, one line" {
    refused 2 figures "arguments: " --results "$F/an/results" extra
}

@test "thumbnail.py: no arguments: exit 2, one line" {
    refused 2 thumbnail "arguments: "
}

@test "thumbnail.py: K not a number: exit 2, one line" {
    refused 2 thumbnail "arguments: " "$F/an/figs/fig3_delay.png" "$T/x.png" two
}

@test "thumbnail.py: K = 0: exit 2, one line" {
    refused 2 thumbnail "arguments: " "$F/an/figs/fig3_delay.png" "$T/x.png" 0
}

@test "thumbnail.py: a missing PNG: exit 2, one line naming it" {
    refused 2 thumbnail "$T/nope.png: " "$T/nope.png" "$T/x.png"
}

@test "thumbnail.py: a file that is not a PNG: exit 2, one line naming it" {
    refused 2 thumbnail "$F/an/sweep.csv: " "$F/an/sweep.csv" "$T/x.png"
}

@test "thumbnail.py: still halves a PNG" {
    run "$PYTHON" analysis/thumbnail.py "$F/an/figs/fig3_delay.png" "$T/small.png"
    assert_success
    run "$PYTHON" -c "import matplotlib.image as m; print(m.imread('$T/small.png').shape[:2])"
    assert_output "(300, 800)"
}

@test "thumbnail.py: an output it cannot write: exit 1, one line naming it" {
    touch "$T/file"
    refused 1 thumbnail "$T/file/x.png: " "$F/an/figs/fig3_delay.png" "$T/file/x.png"
}

@test "animate.py: no arguments: exit 2, one line" {
    refused 2 animate "arguments: "
}

@test "animate.py: MS_PER_FRAME not a number: exit 2, one line" {
    mkdir "$T/frames"
    cp "$F/an/figs/fig3_delay.png" "$T/frames/frame_0.png"
    refused 2 animate "arguments: " "$T/frames" "$T/x.gif" fast
}

@test "animate.py: a missing frame directory: exit 2, one line naming it" {
    refused 2 animate "$T/nope: " "$T/nope" "$T/x.gif"
}

@test "animate.py: a directory without frames: exit 2, one line naming it" {
    mkdir "$T/empty"
    refused 2 animate "$T/empty: " "$T/empty" "$T/x.gif"
}

@test "animate.py: a frame that is not a PNG: exit 2, one line naming the frame" {
    mkdir "$T/frames"
    cp "$F/an/figs/fig3_delay.png" "$T/frames/frame_0.png"
    echo "not a picture" > "$T/frames/frame_60.png"
    refused 2 animate "$T/frames/frame_60.png: " "$T/frames" "$T/x.gif"
    [ ! -e "$T/x.gif" ]
}

@test "animate.py: still writes a GIF of the frames, in time order" {
    mkdir "$T/frames"
    cp "$F/an/figs/fig3_delay.png" "$T/frames/frame_60.png"
    cp "$F/an/figs/fig3_delay.png" "$T/frames/frame_0.png"
    run "$PYTHON" analysis/animate.py "$T/frames" "$T/x.gif" 100 --crop
    assert_success
    assert_output "2 frames -> $T/x.gif"
}

@test "fig3_delay.py: a missing sweep file: exit 2, one line naming it" {
    refused 2 fig3_delay "$T/nope.csv: cannot read" "$T/nope.csv" "$T/x.png"
}

@test "fig_messages.py: a missing sweep file: exit 2, one line naming it" {
    refused 2 fig_messages "$T/nope.csv: cannot read" "$T/nope.csv" "$T/x.png"
}

@test "fig_channel.py: a missing sweep file: exit 2, one line naming it" {
    refused 2 fig_channel "$T/nope.csv: cannot read" "$T/nope.csv" "$T/x.png"
}

@test "fig_macro_micro_sweeps.py: a missing SUMO sweep file: exit 2, one line naming it" {
    refused 2 fig_macro_micro_sweeps "$T/nope.csv: cannot read" "$F/an/sweep.csv" "$T/x.png" \
        --sumo "$T/nope.csv"
}

@test "fig3_delay.py: a directory in place of the sweep file: exit 2, one line naming it" {
    refused 2 fig3_delay "$T: cannot read" "$T" "$T/x.png"
}

@test "fig3_delay.py: a sweep file with a short row: exit 2, one line naming file and line" {
    ragged_sweep
    refused 2 fig3_delay "$T/ragged.csv: line 4: expected" "$T/ragged.csv" "$T/x.png"
}

@test "fig_messages.py: a sweep file with a short row: exit 2, one line naming file and line" {
    ragged_sweep
    refused 2 fig_messages "$T/ragged.csv: line 4: expected" "$T/ragged.csv" "$T/x.png"
}

@test "fig_channel.py: a sweep file with a short row: exit 2, one line naming file and line" {
    ragged_sweep
    refused 2 fig_channel "$T/ragged.csv: line 4: expected" "$T/ragged.csv" "$T/x.png"
}

@test "fig_macro_micro_sweeps.py: a sweep file with a short row: exit 2, one line naming it" {
    ragged_sweep
    refused 2 fig_macro_micro_sweeps "$T/ragged.csv: line 4: expected" "$T/ragged.csv" "$T/x.png" \
        --sumo "$F/an/sweep_sumo.csv"
}

@test "fig_macro_micro.py: a compare.csv with a short row: exit 2, one line naming it" {
    cp -r "$F/an/compare" "$T/compare"
    echo "ctm,full" >> "$T/compare/compare.csv"
    refused 2 fig_macro_micro "$T/compare/compare.csv: line " "$T/compare" "$T/x.png"
}

@test "fig3_delay.py: a sweep file that is not text: exit 2, one line naming it" {
    printf '\377\376\000\001' > "$T/bin.csv"
    refused 2 fig3_delay "$T/bin.csv: not a text file" "$T/bin.csv" "$T/x.png"
}

@test "fig3_delay.py: a NUL byte in the sweep file: exit 2, one line naming it" {
    { head -3 "$F/an/sweep.csv"; printf 'ctm,0.5\000\n'; } > "$T/nul.csv"
    refused 2 fig3_delay "$T/nul.csv: " "$T/nul.csv" "$T/x.png"
}

@test "fig3_delay.py: an output it cannot write: exit 1, one line naming it" {
    touch "$T/file"
    refused 1 fig3_delay "$T/file/x.png: cannot write" "$F/an/sweep.csv" "$T/file/x.png"
}
