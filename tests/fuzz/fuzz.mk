# tests/fuzz/fuzz.mk - fuzzing (included by the Makefile).
#
#   make fuzz                  build the libFuzzer targets (clang, ASan + UBSan)
#                              and run each for FUZZ_SECONDS (default 60)
#   make fuzz FUZZ_SECONDS=20  the same, briefly (CI)
#   make fuzz-build            build them only
#
# Targets (tests/fuzz/fuzz_*.c): scenario (the scenario loader and the
# params.ini round trip), override (--set), csv (every CSV read, csvio) and
# sweep_rows (the reader summarize, resume and merge share).  Each starts
# from tests/fuzz/corpus/TARGET/ (and scenarios/*.ini for scenario), grows
# its corpus in build-fuzz/corpus/TARGET/, and writes any crashing input to
# tests/fuzz/regressions/TARGET/, where `make test` replays it with a plain
# driver (tests/fuzz/replay.c, built by $(CC): no clang needed) once fixed.
# The run fails if a target crashed; its execs are printed per target.

FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_BUILD   ?= build-fuzz
FUZZ_TARGETS  = scenario override csv sweep_rows
FUZZ_SRCS     = $(wildcard src/io/scenario*.c) src/core/params.c src/util/diag.c src/util/decimal.c \
                src/util/safefile.c src/util/csvio.c src/batch/sweep_rows.c \
                src/batch/sweep_channel.c src/io/result_columns.c \
                src/core/corridor.c $(wildcard src/control/*.c) src/core/ctm.c src/core/ctm_corridor.c src/core/draw.c src/core/profile.c src/plant/waves.c \
                src/plant/plant_sumo_check.c src/plant/plant_registry.c
FUZZ_CFLAGS   = -g -O1 -std=c11 -D_POSIX_C_SOURCE=200809L -Isrc -Itests/fuzz \
                -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
FUZZ_BINS     = $(FUZZ_TARGETS:%=$(FUZZ_BUILD)/fuzz_%)
REPLAY_BINS   = $(FUZZ_TARGETS:%=$(BUILD)/fuzz/replay_%)

.PHONY: fuzz fuzz-build fuzz-replay
fuzz-build: $(FUZZ_BINS)

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FUZZ_SRCS) $(wildcard src/*/*.h)
	@command -v $(FUZZ_CC) > /dev/null || \
	    { echo "make fuzz: $(FUZZ_CC) is missing (Debian: apt-get install clang)" >&2; exit 1; }
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $< $(FUZZ_SRCS) -o $@ -lcsv -linih -lgsl -lgslcblas -lm

fuzz: $(FUZZ_BINS)
	@fail=0; for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(FUZZ_BUILD)/corpus/$$t tests/fuzz/regressions/$$t; \
	    seeds=tests/fuzz/corpus/$$t; [ $$t = scenario ] && seeds="$$seeds scenarios"; \
	    echo "== fuzz_$$t: $(FUZZ_SECONDS) s"; \
	    $(FUZZ_BUILD)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -max_len=8192 -timeout=10 \
	        -rss_limit_mb=1024 -print_final_stats=1 \
	        -artifact_prefix=tests/fuzz/regressions/$$t/ \
	        $(FUZZ_BUILD)/corpus/$$t $$seeds > $(FUZZ_BUILD)/fuzz_$$t.log 2>&1 \
	        || { fail=1; echo "fuzz_$$t FOUND A CRASH (kept in tests/fuzz/regressions/$$t/):"; \
	             grep -E 'ERROR|SUMMARY|fuzz check failed' $(FUZZ_BUILD)/fuzz_$$t.log | head -5; }; \
	    grep -E '^stat::number_of_executed_units|^stat::new_units_added' $(FUZZ_BUILD)/fuzz_$$t.log \
	        | sed "s/^/fuzz_$$t: /"; \
	done; exit $$fail

# The plain replay drivers (no libFuzzer), for `make test`.
$(BUILD)/fuzz/%.o: tests/fuzz/%.c tests/fuzz/fuzz.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests/fuzz -c $< -o $@

$(BUILD)/fuzz/replay_%: $(BUILD)/fuzz/replay.o $(BUILD)/fuzz/fuzz_%.o $(BUILD)/libcavsim.a
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

# Replay every regression input and seed through each target.
fuzz-replay: $(REPLAY_BINS)
	@fail=0; for t in $(FUZZ_TARGETS); do \
	    seeds="tests/fuzz/corpus/$$t"; [ $$t = scenario ] && seeds="$$seeds scenarios"; \
	    [ -d tests/fuzz/regressions/$$t ] && seeds="$$seeds tests/fuzz/regressions/$$t"; \
	    $(BUILD)/fuzz/replay_$$t $$seeds || { echo "FAILED: replay_$$t"; fail=1; }; \
	done; exit $$fail
