#!/usr/bin/env bats
# cli_merge.bats - `cavsim sweep --shard K/M` and `cavsim merge` on
# scenarios/short.ini: disjoint shards that cover the sweep, a shard file
# refused as another shard, a merge equal to the uninterrupted sweep that
# resumes as complete, and the merges refused (a shard twice, an old-format
# file).
load helper

S=scenarios/short.ini

setup_file() {
    load helper
    short_sweep_keys "$F/keys.expected"
    short_sweep full "$F/full.csv"
    old_format "$F/full.csv" "$F/old.csv"

    # ---- sweep: shards and merge ----
    for k in 1 2 3; do
        record shard$k "$CAVSIM" sweep "$S" --jobs 2 --quiet --shard $k/3 --out "$F/shard$k.csv"
    done
    record shard_other "$CAVSIM" sweep "$S" --quiet --shard 2/3 --out "$F/shard1.csv"
    record shard_bad "$CAVSIM" sweep "$S" --quiet --shard 4/3 --out "$F/x.csv"
    record merge "$CAVSIM" merge "$F/merged.csv" "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv"
    cp "$F/merged.csv" "$F/merged.before"
    record merged_resume "$CAVSIM" sweep "$S" --quiet --out "$F/merged.csv"
    record merge_twice "$CAVSIM" merge "$F/merged2.csv" "$F/shard1.csv" "$F/shard1.csv"
    record merge_old "$CAVSIM" merge "$F/merged3.csv" "$F/old.csv"
}

# ---- sweep: shards ----

@test "the three shards run" {
    for k in 1 2 3; do assert_recorded_status shard$k 0; done
}

@test "shards are disjoint and cover the sweep" {
    cat "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv" | grep -v '^plant,' |
        cut -d, -f2,3,4,5,7 | sort > "$T/keys.shards"
    assert_same "$T/keys.shards" "$F/keys.expected"
}

@test "shard 1/3 holds a third of the jobs" {
    assert_lines_count "$F/shard1.csv" 21
}

@test "shard 2/3 holds a third of the jobs" {
    assert_lines_count "$F/shard2.csv" 21
}

@test "shard 3/3 holds a third of the jobs" {
    assert_lines_count "$F/shard3.csv" 21
}

@test "the union of the shards equals the full sweep (but wall_s)" {
    cat "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv" | grep -v '^plant,' |
        sed 's/,[^,]*$//' | sort > "$T/shards.nowall"
    nowall "$F/full.csv" > "$T/full.nowall"
    assert_same "$T/shards.nowall" "$T/full.nowall"
}

@test "resuming a shard file as another shard exits 2" {
    assert_recorded_status shard_other 2
}

@test "--shard 4/3 exits 2" {
    assert_recorded_status shard_bad 2
}

@test "merge exits 0" {
    assert_recorded_status merge 0
}

@test "merged keys equal the full sweep's" {
    keys "$F/merged.csv" > "$T/keys.merged"
    assert_same "$T/keys.merged" "$F/keys.expected"
}

@test "a merged file resumes as complete" {
    assert_recorded_status merged_resume 0
    assert_same "$F/merged.csv" "$F/merged.before"
}

@test "merging a shard twice exits 2" {
    assert_recorded_status merge_twice 2
}

@test "merging an old-format file exits 2 with one line" {
    assert_recorded_status merge_old 2
    assert_one_line "$F/merge_old.err" 'older format'
}

@test "... and writes no output" {
    [ ! -e "$F/merged3.csv" ]
}
