# pair_rows.bats - analysis/pair_rows.py on hand-made sweep files whose
# draw-by-draw differences, median, beaten share and sign test are worked
# out by hand.
load helper

HEADER=plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s

# row G RUN CASE TTS [CONTROLLER]: one sweep row (seed 100 + RUN)
row() {
    printf 'sumo,%s,0.1,0.3,%s,%s,%s,%s,10,1,9,0.5,0,,100,100,0,1,3,1,1,1%s\n' \
        "$1" "$2" $((100 + $2)) "$3" "$4" "${5:+,$5}"
}

setup() {
    # A: paper's adaptive at G 0.5 (TTS 10..14) and 1.5 (6 draws, 20 each),
    # jad's adaptive at G 0.5 (TTS 30)
    { echo "$HEADER,controller"
      for r in 0 1 2 3 4; do
          row 0.5 $r none 20 paper; row 0.5 $r adaptive $((10 + r)) paper
          row 0.5 $r adaptive 30 jad
      done
      for r in 0 1 2 3 4 5; do row 1.5 $r adaptive 20 paper; done
    } > "$T/a.csv"
    # B: no controller column, case detectors: 12, 12, 11.5, 10, 10 at G 0.5
    # and a draw A lacks (run 5); 21 at G 1.5
    { echo "$HEADER"
      for v in 0:12 1:12 2:11.5 3:10 4:10 5:99; do row 0.5 "${v%%:*}" detectors "${v#*:}"; done
      for r in 0 1 2 3 4 5; do row 1.5 $r detectors 21; done
    } > "$T/b.csv"
}

@test "differences A - B draw by draw: median, interval, beaten share and sign test by hand" {
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/adaptive "$T/b.csv" detectors
    assert_success
    assert_line --index 0 "G_km,p_p,p_a,pairs,median_diff,median_diff_lo,median_diff_hi,beaten_share,sign_test_p"
    # G 0.5: differences -2, -1, 0.5, 3, 4 (run 5 has no partner): median 0.5;
    # 2 of 5 below -0.01; 3 positive, 2 negative: p = 2 (1 + 5 + 10) / 32 = 1
    local g05
    g05=$(echo "$output" | grep '^0.5,')
    IFS=, read -r g pp pa n med lo hi beaten p <<< "$g05"
    assert_equal "$n" 5
    assert_equal "$med" 0.5
    assert_equal "$beaten" 0.4
    assert_equal "$p" 1
    # a median of resampled values lies within them, and the interval holds the median
    awk -v lo="$lo" -v hi="$hi" 'BEGIN { exit !(lo >= -2 && lo <= 0.5 && hi >= 0.5 && hi <= 4) }'
    # G 1.5: six differences of -1: all beaten, p = 2 / 2^6
    assert_line --index 2 "1.5,0.1,0.3,6,-1,-1,-1,1,0.03125"
}

@test "the same file on both sides, another column, and a seeded interval that repeats" {
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" jad/adaptive "$T/a.csv" paper/adaptive --seed 7
    assert_success
    first=$output
    # jad 30 against paper 10..14: differences 20, 19, 18, 17, 16, all positive
    assert_line --index 1 --regexp '^0\.5,0\.1,0\.3,5,18,1[6-9](\.[0-9]+)?,(19|20)(\.[0-9]+)?,0,0\.0625$'
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" jad/adaptive "$T/a.csv" paper/adaptive --seed 7
    assert_equal "$output" "$first"
    # fuel_kg is 1 in every row: no difference, no sign
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" jad/adaptive "$T/a.csv" paper/adaptive \
        --column fuel_kg
    assert_line --index 1 "0.5,0.1,0.3,5,0,0,0,0,1"
}

@test "bad input: one line, exit 2" {
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/adaptive "$T/b.csv" paper/detectors
    assert_failure 2
    assert_output "pair_rows.py: $T/b.csv: no controller column, so select a case only, not 'paper/detectors'"
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/full "$T/b.csv" detectors
    assert_failure 2
    assert_output "pair_rows.py: $T/a.csv: no row of paper/full"
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/adaptive "$T/nosuch.csv" detectors
    assert_failure 2
    assert_output --regexp "^pair_rows.py: $T/nosuch.csv: cannot read: "
    sed -i 's/^sumo,0.5,0.1,0.3,\([0-9]\),1\([0-9]*\),/sumo,0.5,0.1,0.3,\1,9\2,/' "$T/b.csv"
    sed -i '/^sumo,1.5/d' "$T/b.csv"
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/adaptive "$T/b.csv" detectors
    assert_failure 2
    assert_output "pair_rows.py: $T/b.csv: no draw of paper/adaptive in $T/a.csv is also a draw of detectors"
    run "$PYTHON" analysis/pair_rows.py "$T/a.csv" paper/adaptive "$T/b.csv" detectors --resamples 0
    assert_failure 2
    assert_output --partial "pair_rows.py: arguments: --resamples must be at least 1"
}
