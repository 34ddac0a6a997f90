# fibrilnet: one hand-written Makefile; PETSc through pkg-config, compiled with mpicc.
CC       = mpicc
# SLEPc's flags include PETSc's.
PETSC_CFLAGS := $(shell pkg-config --cflags SLEPc)
PETSC_LIBS   := $(shell pkg-config --libs SLEPc)
CFLAGS  ?= -O2 -g
CFLAGS  += -std=gnu11 -Wall -Wextra -Wno-unused-parameter -Iinclude -I/usr/include/suitesparse $(PETSC_CFLAGS)
LDLIBS   = $(PETSC_LIBS) -lcholmod -lmetis -llapack -lblas -lm
# make WERROR=1: warnings are errors (CI).
ifdef WERROR
CFLAGS  += -Werror
endif

# make SAN=1 (and make test SAN=1): AddressSanitizer + UndefinedBehaviorSanitizer,
# UB fatal; objects and tests in build-san/, the binary bin-san/fibrilnet, so a
# sanitized build never mixes with the normal one in build/ and bin/. Leaks
# inside OpenMPI/PETSc initialisation are suppressed by tests/lsan.supp only.
ifdef SAN
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
CFLAGS  += $(SANFLAGS)
BUILD   := build-san
BIN     := bin-san
TESTENV := FIBRILNET=$(BIN)/fibrilnet FIBRILNET_BUILD=$(BUILD) \
           ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0:malloc_context_size=30 \
           LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
BUILD   := build
BIN     := bin
TESTENV :=
endif

SOURCES  := $(filter-out src/cli/main.c,$(wildcard src/*/*.c))
OBJECTS  := $(SOURCES:%.c=$(BUILD)/%.o)
TESTS    := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(wildcard tests/unit/test_*.c))
# Unit tests of code that spans ranks, run by the e2e tests under mpirun.
MPITESTS := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(wildcard tests/unit/mpi_*.c))
BENCHES  := $(patsubst bench/%.c,$(BUILD)/bench/%,$(wildcard bench/*.c))
HEADERS  := $(wildcard include/*.h include/fibrilnet/*.h src/*/*.h)

all: $(BIN)/fibrilnet $(TESTS) $(MPITESTS) $(BENCHES)

# The source revision, recorded in every run's options.txt and checkpoint:
# build_id.h is rewritten only when it changes, so only build.c recompiles.
REVISION := $(shell git describe --always --dirty --abbrev=12 2>/dev/null || echo unknown)
$(BUILD)/build_id.h: FORCE
	@mkdir -p $(BUILD)
	@echo '#define FN_BUILD_REVISION "$(REVISION)"' > $@.new
	@cmp -s $@.new $@ && rm $@.new || mv $@.new $@
$(BUILD)/src/util/build.o: $(BUILD)/build_id.h
$(BUILD)/src/util/build.o: CFLAGS += -I$(BUILD)
FORCE:
.PHONY: FORCE

$(BUILD)/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libfibrilnet.a: $(OBJECTS)
	rm -f $@ && ar rcs $@ $^

$(BIN)/fibrilnet: $(BUILD)/src/cli/main.o $(BUILD)/libfibrilnet.a
	@mkdir -p $(BIN)
	$(CC) $(CFLAGS) $^ -o $@ $(LDLIBS)

$(BUILD)/tests/%: tests/unit/%.c $(wildcard tests/unit/*.h) $(BUILD)/libfibrilnet.a $(HEADERS)
	@mkdir -p $(BUILD)/tests
	$(CC) $(CFLAGS) -Itests/unit $< $(BUILD)/libfibrilnet.a -o $@ $(LDLIBS)

$(BUILD)/bench/%: bench/%.c $(BUILD)/libfibrilnet.a $(HEADERS)
	@mkdir -p $(BUILD)/bench
	$(CC) $(CFLAGS) $< $(BUILD)/libfibrilnet.a -o $@ $(LDLIBS)

test: all
	@$(TESTENV) tests/run

FORMATTED := $(wildcard src/*/*.c src/*/*.h include/*.h include/fibrilnet/*.h tests/unit/*.c tests/unit/*.h bench/*.c)
format:
	clang-format -i $(FORMATTED)

# Fails, naming the files, when clang-format would change any (CI).
format-check:
	@clang-format --dry-run -Werror $(FORMATTED)

clean:
	rm -rf build bin build-san bin-san

.PHONY: all test format format-check clean

# make valgrind: a small ramp to failure (12 fibrils, 51 equilibria, about 40 s
# here) under valgrind memcheck with bin/fibrilnet; fails on any invalid
# access, use of uninitialised memory or definite leak. tests/valgrind.supp
# (and OpenMPI's own file) leave out only OpenMPI's start-up and shut-down.
# Not part of make test; valgrind cannot run the SAN=1 binary.
VALGRIND_RUN := ramp -fibrils 12 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25 -strain_max 0.4 -strain_step 0.05 \
                -break_link_strain 0.05 -break_disorder uniform -failure_stress_fraction 0.9
VALGRIND     := valgrind -q --error-exitcode=1 --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
                --num-callers=30 --suppressions=tests/valgrind.supp $(addprefix --suppressions=,$(wildcard /usr/share/openmpi/openmpi-valgrind.supp))
valgrind: $(BIN)/fibrilnet
	@test -z "$(SAN)" || { echo "make valgrind: not with SAN=1 (valgrind cannot run AddressSanitizer binaries)"; exit 1; }
	@out=$$(mktemp -d) && OPENBLAS_NUM_THREADS=1 $(VALGRIND) $(BIN)/fibrilnet $(VALGRIND_RUN) -out $$out/ramp > $$out/log 2>&1; \
	status=$$?; grep '^==' $$out/log; grep -q 'the sample failed' $$out/log || { tail -3 $$out/log; [ $$status -ne 0 ] || status=2; }; \
	rm -rf $$out; if [ $$status -eq 0 ]; then echo "valgrind: clean"; else echo "valgrind: failed (status $$status)"; exit 1; fi

.PHONY: valgrind

# make fuzz: each reader of outside data (tests/fuzz/fuzz_*.c: the network
# file, curve files, list options) under libFuzzer with AddressSanitizer and
# UndefinedBehaviorSanitizer for FUZZ_SECONDS each, from its seed corpus in
# tests/fuzz/corpus/<target>/. Built with clang into build-fuzz/ (never build/);
# needs clang and libFuzzer (Debian: clang and libclang-rt-14-dev). Findings are
# written to build-fuzz/findings/<target>/; the summary gives executions and
# findings per target. make fuzz-build only builds.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_FLAGS   := -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
FUZZ_CFLAGS   = -std=gnu11 -Iinclude -I/usr/include/suitesparse $(PETSC_CFLAGS) $(shell mpicc -showme:compile 2>/dev/null)
FUZZ_LDLIBS   = $(LDLIBS) $(shell mpicc -showme:link 2>/dev/null)
FUZZ_OBJECTS := $(SOURCES:%.c=build-fuzz/%.o)
FUZZ_TARGETS := $(patsubst tests/fuzz/%.c,build-fuzz/%,$(wildcard tests/fuzz/fuzz_*.c))

fuzz-check:
	@printf 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { return 0; }\n' > /tmp/fibrilnet-fuzz-check.$$$$.c; \
	if ! $(FUZZ_CC) -fsanitize=fuzzer,address,undefined /tmp/fibrilnet-fuzz-check.$$$$.c -o /tmp/fibrilnet-fuzz-check.$$$$ >/dev/null 2>&1; then \
	  rm -f /tmp/fibrilnet-fuzz-check.$$$$*; \
	  echo "make fuzz: '$(FUZZ_CC) -fsanitize=fuzzer,address,undefined' does not link: install clang and libFuzzer (Debian: apt-get install clang libclang-rt-14-dev)"; exit 1; fi; \
	rm -f /tmp/fibrilnet-fuzz-check.$$$$*

build-fuzz/%.o: %.c $(HEADERS) | fuzz-check
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CFLAGS) -c $< -o $@

build-fuzz/libfibrilnet.a: $(FUZZ_OBJECTS)
	rm -f $@ && ar rcs $@ $^

build-fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h build-fuzz/libfibrilnet.a $(HEADERS) | fuzz-check
	$(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer $(FUZZ_CFLAGS) -Itests/fuzz $< build-fuzz/libfibrilnet.a -o $@ $(FUZZ_LDLIBS)

fuzz-build: $(FUZZ_TARGETS)

fuzz: fuzz-build
	@tests/fuzz/run $(FUZZ_SECONDS) $(notdir $(FUZZ_TARGETS))

.PHONY: fuzz fuzz-build fuzz-check

fuzz-clean:
	rm -rf build-fuzz

.PHONY: fuzz-clean
