# cavsim - build, test and benchmark.
#
#   make              build build/cavsim (and the SUMO network)
#   make test         build and run every test
#   make check        make test, then each fuzz target for 20 s (the README's test
#                     command, and what CI runs)
#   make SAN=1 test   the same under AddressSanitizer + UBSan
#   make fuzz         libFuzzer targets, each run FUZZ_SECONDS (tests/fuzz/fuzz.mk)
#   make bench        run the benchmarks and print figures (~1 min; FULL=1: long)
#   make reproduce    the main job (README)
#   make figures      redraw the figures from existing CSVs
#
# Source layout: one folder a layer (src/util, core, plant, estimation,
# control, experiment, io, batch, cli: README "Layout"); every src/*/*.c
# outside src/cli goes into build/libcavsim.a, src/cli is the program; every
# tests/test_*.c is one test program.  The SUMO shim and the network have
# their own fragments (src/plant/sumo.mk,
# sumo_net/net.mk), the figures theirs (analysis/analysis.mk).

CC      ?= cc
CXX     ?= c++
BUILD   ?= build
PYTHON  ?= /usr/bin/python3

WARN     = -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
CFLAGS  ?= -O3 -g
CFLAGS  += -std=c11 -D_POSIX_C_SOURCE=200809L $(WARN) -MMD -MP -Isrc -Iinclude
# No errno from libm and no trapping floating point (cavsim reads neither):
# lets the compiler inline sqrt and vectorise the cell loops; no result changes.
CFLAGS  += -fno-math-errno -fno-trapping-math
CXXFLAGS ?= -O2 -g
CXXFLAGS += -std=c++17 -Wall -Wextra -MMD -MP -Isrc
LDLIBS   = -lcsv -linih -lgsl -lgslcblas -lm
ifeq ($(WERROR),1)
CFLAGS  += -Werror
endif
ifeq ($(SAN),1)
BUILD   := build-san
CFLAGS  += -O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
CXXFLAGS += -O1 -fsanitize=address,undefined -fno-omit-frame-pointer
LDFLAGS += -fsanitize=address,undefined
export ASAN_OPTIONS = detect_leaks=1
export LSAN_OPTIONS = suppressions=$(CURDIR)/tests/lsan.supp
export UBSAN_OPTIONS = print_stacktrace=1
endif

LIB_SRCS  = $(filter-out src/cli/%,$(wildcard src/*/*.c))
LIB_OBJS  = $(LIB_SRCS:src/%.c=$(BUILD)/obj/%.o)
CLI_SRCS  = $(wildcard src/cli/*.c)
CLI_OBJS  = $(CLI_SRCS:src/%.c=$(BUILD)/obj/%.o)
TEST_SRCS = $(wildcard tests/test_*.c)
TEST_BINS = $(TEST_SRCS:tests/%.c=$(BUILD)/tests/%)
BENCH_SRCS = $(wildcard tests/bench_*.c)
BENCH_BINS = $(BENCH_SRCS:tests/%.c=$(BUILD)/tests/%)

# The default goal comes first, before the fragments add their own rules.
.DEFAULT_GOAL := all

# Filled by src/plant/sumo.mk: the SUMO shim modules the program loads.
SUMO_MODULES =
-include src/plant/sumo.mk
-include sumo_net/net.mk
-include analysis/analysis.mk
-include tests/fuzz/fuzz.mk
-include src/api/install.mk

.PHONY: all test check bench clean reproduce deps lint
.SECONDARY:
all: $(BUILD)/cavsim $(BUILD)/libcavsim.so $(SUMO_MODULES) $(NET_FILES)

# Provenance: the version and the git commit, compiled into version.o
# (cavsim --version, FILE.meta, summary.csv, params.ini).  The header is
# rewritten only when its text changes, so a new commit (or a tree that
# becomes dirty) rebuilds version.o and relinks, and nothing else.
# GIT_OPTIONAL_LOCKS=0: reading the state never takes the index lock.
VERSION    = 1.0
GIT_COMMIT := $(shell c=$$(git -C $(CURDIR) rev-parse --short=12 HEAD 2>/dev/null) && \
	{ [ -z "$$(GIT_OPTIONAL_LOCKS=0 git -C $(CURDIR) status --porcelain --untracked-files=no 2>/dev/null)" ] \
	  && echo $$c || echo $$c-dirty; } || echo unknown)
VERSION_H  = $(BUILD)/gen/cavsim_version.h

.PHONY: FORCE
$(VERSION_H): FORCE
	@mkdir -p $(dir $@)
	@printf '#define CAVSIM_VERSION "%s"\n#define CAVSIM_COMMIT "%s"\n' '$(VERSION)' '$(GIT_COMMIT)' > $@.tmp
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi

$(BUILD)/obj/util/version.o: src/util/version.c $(VERSION_H)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -I$(BUILD)/gen -c $< -o $@

$(BUILD)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libcavsim.a: $(LIB_OBJS)
	@rm -f $@
	ar rcs $@ $^

# The shared library of include/cavsim.h (the Python package loads it): the
# library's sources compiled again -fPIC into $(BUILD)/pic/, so the program
# and the static library keep their non-PIC code; only cavsim_* exported
# (src/api/libcavsim.map).  The SUMO modules are found as the program finds
# them (src/plant/sumo_load.c) or through CAVSIM_SUMO_LIBDIR.
PIC_OBJS = $(LIB_SRCS:src/%.c=$(BUILD)/pic/%.o)
PIC_FLAGS = -fPIC -fno-semantic-interposition

$(BUILD)/pic/util/version.o: src/util/version.c $(VERSION_H)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PIC_FLAGS) -I$(BUILD)/gen -c $< -o $@

$(BUILD)/pic/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PIC_FLAGS) -c $< -o $@

# Its soname is libcavsim.so.1, so a program linked with -lcavsim asks the
# loader for that name: the link beside it is what the loader finds
# (LD_LIBRARY_PATH=build, or an install that copies both).
$(BUILD)/libcavsim.so: $(PIC_OBJS) src/api/libcavsim.map
	$(CC) $(LDFLAGS) -shared -Wl,--version-script=src/api/libcavsim.map -Wl,-soname,libcavsim.so.1 \
	    -o $@ $(PIC_OBJS) $(LDLIBS) -ldl
	ln -sf libcavsim.so $(BUILD)/libcavsim.so.1

# The command line's parts but main(), for the tests of the CLI's tables.
$(BUILD)/libcavsim-cli.a: $(filter-out $(BUILD)/obj/cli/cavsim.o,$(CLI_OBJS))
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/cavsim: $(BUILD)/obj/cli/cavsim.o $(BUILD)/libcavsim-cli.a $(BUILD)/libcavsim.a
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests -c $< -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(BUILD)/libcavsim-cli.a $(BUILD)/libcavsim.a
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS) -lcmocka

# Controller plug-ins built only for the tests: each tests/plugins/NAME.c, on
# include/cavsim.h alone, becomes $(BUILD)/tests/plugins/NAME.so, loaded with
# `cavsim --plugin`, cavsim_load_plugin or cavsim.load_plugin (Python).
PLUGIN_SRCS = $(wildcard tests/plugins/*.c)
PLUGIN_SOS  = $(PLUGIN_SRCS:tests/plugins/%.c=$(BUILD)/tests/plugins/%.so)
$(BUILD)/tests/plugins/%.so: tests/plugins/%.c include/cavsim.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -fPIC -shared -o $@ $< $(LDFLAGS)

# The Python package's tests (tests/python, Debian's python3-pytest) run on
# $(BUILD)/libcavsim.so; under SAN=1 the interpreter preloads the sanitizer.
PYTEST_ENV = CAVSIM=$(CURDIR)/$(BUILD)/cavsim BUILD=$(BUILD) \
             CAVSIM_LIB=$(CURDIR)/$(BUILD)/libcavsim.so PYTHONDONTWRITEBYTECODE=1
ifeq ($(SAN),1)
PYTEST_ENV += LD_PRELOAD="$$($(CC) -print-file-name=libasan.so) $$($(CC) -print-file-name=libubsan.so)" \
              ASAN_OPTIONS=detect_leaks=0
endif

test: $(BUILD)/cavsim $(BUILD)/libcavsim.so $(SUMO_MODULES) $(TEST_BINS) $(NET_FILES) $(REPLAY_BINS) \
      $(PLUGIN_SOS)
	@fail=0; start=$$(date +%s); $(MAKE) --no-print-directory -s fuzz-replay || fail=1; \
	CAVSIM=$(CURDIR)/$(BUILD)/cavsim BUILD=$(BUILD) PYTHON=$(PYTHON) \
	    tests/run_tests.sh $(TEST_BINS) || fail=1; \
	echo "== pytest tests/python"; pstart=$$(date +%s); \
	$(PYTEST_ENV) $(PYTHON) -m pytest -v --durations=10 -p no:cacheprovider tests/python || \
	    { echo "FAILED: pytest"; fail=1; }; \
	echo "== pytest: $$(($$(date +%s) - pstart)) s"; \
	echo "== make test: $$(($$(date +%s) - start)) s"; exit $$fail

check:
	@$(MAKE) --no-print-directory lint
	@$(MAKE) --no-print-directory test
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=20

# make lint: zero findings from each of
#  - the layer rule of src/ (tests/lint/check_layers.py: one folder a layer,
#    includes only from itself and below, no include cycle);
#  - cppcheck (warning, style, performance, portability);
#  - clang-tidy's readability-function-size: no function over 80 lines;
#  - clang-format 14 against .clang-format (the layout, without rewriting);
#  - every src/ path named in docs/*.md, README.md and src/'s comments
#    exists (tests/lint/check_paths.py);
#  - tests/MAP.md lists every file under tests/ against what it tests, and
#    every path it names exists (tests/lint/check_map.py).
#  - the plug-in contracts (tests/lint/check_contracts.py): no .c file in
#    src/ over 700 lines (a table of data between "lint: data table begin"
#    and "lint: data table end" comments aside), no plant name compared
#    outside src/plant/.
LINT_C    = $(wildcard src/*.c src/*/*.c)
LINT_CPP  = $(wildcard src/*.cpp src/*/*.cpp)
LINT_ALL  = $(LINT_C) $(LINT_CPP) $(wildcard src/*.h src/*/*.h include/*.h tests/*.c tests/*.h)
LINT_DEFS = -D_POSIX_C_SOURCE=200809L -Isrc -Iinclude -I$(BUILD)/gen
LINT_SIZE = -checks='-*,readability-function-size' --warnings-as-errors='*' \
            -config='{CheckOptions: [{key: readability-function-size.LineThreshold, value: 80}]}'
lint: $(VERSION_H)
	@for t in cppcheck clang-tidy clang-format; do command -v $$t > /dev/null || \
	    { echo "make lint: $$t is missing (Debian: apt-get install $$t)" >&2; exit 1; }; done
	$(PYTHON) tests/lint/check_layers.py src
	$(PYTHON) tests/lint/check_contracts.py src
	cppcheck --error-exitcode=1 --enable=warning,style,performance,portability --std=c11 \
	    --inline-suppr -q --template='{file}:{line}: {id}: {message}' $(LINT_DEFS) $(LINT_C)
	clang-tidy --quiet $(LINT_SIZE) $(LINT_C) -- -std=c11 $(LINT_DEFS) 2> /dev/null
	clang-tidy --quiet $(LINT_SIZE) $(LINT_CPP) -- -std=c++17 -DSHIM_LIBSUMO $(LINT_DEFS) 2> /dev/null
	clang-format --dry-run -Werror $(LINT_ALL)
	$(PYTHON) tests/lint/check_paths.py docs/*.md README.md src
	$(PYTHON) tests/lint/check_map.py
	@echo "make lint: clean"

# make mutants: the mutation check (tests/mutants/run.py, issue 35): each
# one-line bug of tests/mutants/mutants.txt in turn, built into
# build-mutants/ and run against the C unit tests and pytest; prints each
# mutant's verdict (killed and by what, survived, n/a) and the score.  Not
# part of make check (about 20 minutes on two loaded cores: ~3 min to build
# and test the tree once, then 10-60 s a mutant); run it before calling done an
# issue that touches the model core, estimation, control or reporting.
.PHONY: mutants
mutants:
	$(PYTHON) tests/mutants/run.py tests/mutants/mutants.txt

# make bench: about a minute; make bench FULL=1: the long measurements
# (whole paper sweep, SUMO hours, both read methods per backend).
bench: $(BUILD)/cavsim $(BUILD)/libcavsim.so $(SUMO_MODULES) $(BENCH_BINS) $(NET_FILES)
	@for b in $(BENCH_BINS); do BENCH_FULL=$(FULL) BUILD=$(BUILD) $$b || exit 1; done
	@BENCH_FULL=$(FULL) CAVSIM_LIB=$(CURDIR)/$(BUILD)/libcavsim.so PYTHONDONTWRITEBYTECODE=1 \
	    $(PYTHON) tests/python/bench_api.py
	@BENCH_FULL=$(FULL) CAVSIM_LIB=$(CURDIR)/$(BUILD)/libcavsim.so PYTHONDONTWRITEBYTECODE=1 \
	    $(PYTHON) tests/python/bench_env.py
	@BENCH_FULL=$(FULL) CAVSIM=$(CURDIR)/$(BUILD)/cavsim tests/bench_cli.sh

# The main job (README): check/install the Debian packages, build, run the
# paper's CTM sweep, print its summary, run the Fig. 4 and the CTM-vs-SUMO
# draws, a small SUMO sweep (FULL=1: the whole grid), and draw every figure.
RESULTS    ?= results
FIG4_SEED  ?= 30
JOBS       ?= $(shell nproc)
ifeq ($(FULL),1)
SUMO_SWEEP_ARGS =
else
SUMO_SWEEP_ARGS = --runs 2 --set sweep.gap_km=0.5,1.5 --set sweep.p_probe=0.1,0.5
endif

deps:
	@.ci/deps.sh --install

reproduce: deps
	@$(MAKE) --no-print-directory all
	@mkdir -p $(RESULTS)
	$(BUILD)/cavsim sweep scenarios/paper.ini --jobs $(JOBS) --out $(RESULTS)/sweep_ctm.csv
	$(BUILD)/cavsim summarize $(RESULTS)/sweep_ctm.csv | tee $(RESULTS)/summary_ctm.txt
	$(BUILD)/cavsim summarize $(RESULTS)/sweep_ctm.csv --csv > $(RESULTS)/summary_ctm.csv
	$(PYTHON) analysis/paper_metric.py $(RESULTS)/sweep_ctm.csv | tee $(RESULTS)/paper_metric_ctm.txt
	for c in none predefined adaptive full; do \
	    $(BUILD)/cavsim run scenarios/paper.ini --seed $(FIG4_SEED) --case $$c \
	        --out $(RESULTS)/fig4/$$c || exit 1; done
	$(BUILD)/cavsim compare scenarios/sumo_fit.ini --seed $(FIG4_SEED) --out $(RESULTS)/compare
	$(BUILD)/cavsim sweep scenarios/sumo_fit.ini --plant sumo --jobs $(JOBS) $(SUMO_SWEEP_ARGS) \
	    --out $(RESULTS)/sweep_sumo.csv
	$(BUILD)/cavsim summarize $(RESULTS)/sweep_sumo.csv | tee $(RESULTS)/summary_sumo.txt
	$(BUILD)/cavsim sweep scenarios/sumo_fit.ini --plant ctm --jobs $(JOBS) $(SUMO_SWEEP_ARGS) \
	    --out $(RESULTS)/sweep_ctm_fit.csv
	@$(MAKE) --no-print-directory figures RESULTS=$(RESULTS)

clean:
	rm -rf build build-san build-fuzz build-mutants

-include $(LIB_OBJS:.o=.d) $(PIC_OBJS:.o=.d) $(CLI_OBJS:.o=.d) $(TEST_BINS:=.d) $(BENCH_BINS:=.d) \
    $(wildcard $(BUILD)/fuzz/*.d)
