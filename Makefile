# saw -- build, test, bench, run.  `make help` lists the targets.
#
# Libraries: build/libsaw_runtime.a (runtime/: config, tables, simulation; no solver, no
# LAPACKE) and build/libsaw_gen.a (generator/: beam, sections, aeroelastic solver, sweep).
# Programs: build/saw-gen, build/saw-sim.  Tests: tests/test_<module>.c (Criterion).

CC      ?= gcc
PREFIX  ?= /usr/local
BUILD   ?= build
PKGS    := hdf5 lapacke criterion inih nettle
CSTD    := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE
WARN    := -Wall -Wextra -Werror -Wshadow -Wno-unused-parameter
OPT     ?= -O2 -g
SAN     ?=

# Missing dependencies: install them when root, otherwise say how.
DEPS_OK := $(shell pkg-config --exists $(PKGS) 2>/dev/null && test -f /usr/include/Random123/philox.h && echo yes)
ifneq ($(DEPS_OK),yes)
  ifeq ($(shell id -u),0)
    $(info saw: installing missing Debian packages with tools/install-deps.sh)
    $(shell sh tools/install-deps.sh >&2)
  else
    $(error missing dependencies; run: sudo sh tools/install-deps.sh)
  endif
endif

PKG_CFLAGS := $(shell pkg-config --cflags hdf5 inih nettle)
PKG_LIBS   := $(shell pkg-config --libs hdf5 lapacke inih nettle) -lhdf5_hl -llapack -lblas
HDF5_LIBDIR := $(patsubst -L%,%,$(filter -L%,$(shell pkg-config --libs-only-L hdf5)))
CRIT_LIBS  := $(shell pkg-config --libs criterion)

SAW_VERSION := $(shell git describe --always --dirty 2>/dev/null || echo unknown)

CFLAGS  += -DSAW_VERSION=\"$(SAW_VERSION)\" $(CSTD) $(WARN) $(OPT) $(SAN) -fopenmp -Iinclude $(PKG_CFLAGS) -MMD -MP
LDFLAGS += $(SAN) -fopenmp $(addprefix -L,$(HDF5_LIBDIR))
LDLIBS  += $(PKG_LIBS) -lm

RT_SRC   := $(filter-out runtime/saw-sim.c runtime/cmd_%.c,$(wildcard runtime/*.c))
GEN_SRC  := $(filter-out generator/saw-gen.c generator/cmd_%.c,$(wildcard generator/*.c))
SIM_SRC  := runtime/saw-sim.c $(wildcard runtime/cmd_*.c)
GENP_SRC := generator/saw-gen.c $(wildcard generator/cmd_*.c)
TEST_SRC := $(wildcard tests/test_*.c)
BENCH_SRC := $(wildcard tests/bench_*.c)

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))
RT_LIB  := $(BUILD)/libsaw_runtime.a
GEN_LIB := $(BUILD)/libsaw_gen.a
PROGS   := $(BUILD)/saw-gen $(BUILD)/saw-sim
TESTS   := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
BENCHES := $(patsubst tests/%.c,$(BUILD)/tests/%,$(BENCH_SRC))

.SECONDARY:
.PHONY: all test asan bench run clean install help tables check-runtime
all: $(RT_LIB) $(GEN_LIB) $(PROGS)

help:
	@echo "make all | test | asan | bench | run | tables | install PREFIX=... | clean"

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(RT_LIB): $(call obj,$(RT_SRC))
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(GEN_LIB): $(call obj,$(GEN_SRC))
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/saw-gen: $(call obj,$(GENP_SRC)) $(GEN_LIB) $(RT_LIB)
	$(CC) $(LDFLAGS) -o $@ $(call obj,$(GENP_SRC)) $(GEN_LIB) $(RT_LIB) $(LDLIBS)

$(BUILD)/saw-sim: $(call obj,$(SIM_SRC)) $(GEN_LIB) $(RT_LIB)
	$(CC) $(LDFLAGS) -o $@ $(call obj,$(SIM_SRC)) $(GEN_LIB) $(RT_LIB) $(LDLIBS)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(GEN_LIB) $(RT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(GEN_LIB) $(RT_LIB) $(LDLIBS) $(CRIT_LIBS)

# The runtime library must link on its own: no generator symbol, no LAPACK.
check-runtime: $(RT_LIB)
	@! nm -u $(RT_LIB) | grep -E ' (saw_(beam|section|airfoil|aero|sweep)_|LAPACKE_)' \
	  || (echo "runtime library depends on the generator or LAPACKE" && false)

# Tests run from the repo root (they use tables/ and build/); SAW_BIN points at programs.
test: all $(TESTS) check-runtime
	@set -e; for t in $(TESTS); do echo "== $$t"; \
	  SAW_BIN=$(abspath $(BUILD)) OMP_NUM_THREADS=2 OPENBLAS_NUM_THREADS=1 $$t --jobs 2 || exit 1; done
	@echo "all tests passed"

asan:
	$(MAKE) BUILD=build/asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined" test

bench: all $(BENCHES)
	@for b in $(BENCHES); do echo "== $$b"; SAW_BIN=$(abspath $(BUILD)) OPENBLAS_NUM_THREADS=1 $$b || exit 1; done

tables/default.h5: tables/default.ini $(BUILD)/saw-gen
	$(BUILD)/saw-gen sweep --config tables/default.ini -o $@

tables: tables/default.h5

run: all
	@sh tools/run.sh

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include/saw
	install -m 755 $(PROGS) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 $(RT_LIB) $(GEN_LIB) $(DESTDIR)$(PREFIX)/lib/
	install -m 644 include/saw/*.h $(DESTDIR)$(PREFIX)/include/saw/

clean:
	rm -rf build out

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
