#!/usr/bin/env bats
# analysis.bats - the figure scripts on synthetic CSVs (analysis/test_figures.py):
# every PNG drawn at its size and not blank (the SUMO figures too, through the
# driver), bad input rejected with exit 2 and one line naming the file.  The
# script prints an "ok" line per check it passed; each @test here wants one
# of them, so a check that goes missing from the script fails here.
# PYTHON may name the interpreter (Debian's, with matplotlib and numpy).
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
    has_ok "bad input -> analysis: $F/an/sweep_old.csv"
}

@test "bad input rejected with exit 2 and one line naming sweep.csv" {
    has_ok "bad input -> analysis: $F/an/sweep.csv"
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
    has_ok "bad input -> analysis: $F/an/bad/nope.csv" 1
}

@test "bad input rejected with exit 2 and one line naming bad/nope.csv (2 of 2)" {
    has_ok "bad input -> analysis: $F/an/bad/nope.csv" 2
}

@test "bad input rejected with exit 2 and one line naming bad/nocol.csv" {
    has_ok "bad input -> analysis: $F/an/bad/nocol.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/nonnum.csv" {
    has_ok "bad input -> analysis: $F/an/bad/nonnum.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/empty.csv" {
    has_ok "bad input -> analysis: $F/an/bad/empty.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/fig4/none/density.csv" {
    has_ok "bad input -> analysis: $F/an/bad/fig4/none/density.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/fig4/adaptive/estimate.csv" {
    has_ok "bad input -> analysis: $F/an/bad/fig4/adaptive/estimate.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/nodir" {
    has_ok "bad input -> analysis: $F/an/bad/nodir"
}

@test "bad input rejected with exit 2 and one line naming bad/compare/compare.csv" {
    has_ok "bad input -> analysis: $F/an/bad/compare/compare.csv"
}

@test "bad input rejected with exit 2 and one line naming bad/compare/sumo/none/params.ini" {
    has_ok "bad input -> analysis: $F/an/bad/compare/sumo/none/params.ini"
}
