# cavsim - build, test and benchmark.
#
#   make              build build/cavsim (and the SUMO network)
#   make test         build and run every test
#   make SAN=1 test   the same under AddressSanitizer + UBSan
#   make bench        run the benchmarks and print figures
#   make reproduce    the main job (README)
#   make figures      redraw the figures from existing CSVs
#
# Source layout: every src/*.c except src/cavsim.c goes into
# build/libcavsim.a; every tests/test_*.c is one test program.  The SUMO
# shim and the network have their own fragments (src/sumo.mk,
# sumo_net/net.mk), the figures theirs (analysis/analysis.mk).

CC      ?= cc
CXX     ?= c++
BUILD   ?= build
PYTHON  ?= /usr/bin/python3

WARN     = -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
CFLAGS  ?= -O2 -g
CFLAGS  += -std=c11 -D_POSIX_C_SOURCE=200809L $(WARN) -MMD -MP -Isrc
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

LIB_SRCS  = $(filter-out src/cavsim.c,$(wildcard src/*.c))
LIB_OBJS  = $(LIB_SRCS:src/%.c=$(BUILD)/obj/%.o)
TEST_SRCS = $(wildcard tests/test_*.c)
TEST_BINS = $(TEST_SRCS:tests/%.c=$(BUILD)/tests/%)
BENCH_SRCS = $(wildcard tests/bench_*.c)
BENCH_BINS = $(BENCH_SRCS:tests/%.c=$(BUILD)/tests/%)

# The default goal comes first, before the fragments add their own rules.
.DEFAULT_GOAL := all

# Filled by src/sumo.mk: shim objects and the SUMO libraries they need.
SHIM_OBJS =
SHIM_LIBS =
-include src/sumo.mk
-include sumo_net/net.mk
-include analysis/analysis.mk

.PHONY: all test bench clean reproduce figures check-deps
all: $(BUILD)/cavsim $(NET_FILES)

$(BUILD)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libcavsim.a: $(LIB_OBJS) $(SHIM_OBJS)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/cavsim: $(BUILD)/obj/cavsim.o $(BUILD)/libcavsim.a
	$(CXX) $(LDFLAGS) -o $@ $^ $(SHIM_LIBS) $(LDLIBS)

$(BUILD)/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests -c $< -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(BUILD)/libcavsim.a
	$(CXX) $(LDFLAGS) -o $@ $^ $(SHIM_LIBS) $(LDLIBS) -lcmocka

test: $(BUILD)/cavsim $(TEST_BINS) $(NET_FILES)
	@CAVSIM=$(CURDIR)/$(BUILD)/cavsim BUILD=$(BUILD) PYTHON=$(PYTHON) \
	    tests/run_tests.sh $(TEST_BINS)

bench: $(BUILD)/cavsim $(BENCH_BINS) $(NET_FILES)
	@for b in $(BENCH_BINS); do $$b || exit 1; done
	@CAVSIM=$(CURDIR)/$(BUILD)/cavsim tests/bench_cli.sh

clean:
	rm -rf build build-san

-include $(LIB_OBJS:.o=.d) $(BUILD)/obj/cavsim.d
