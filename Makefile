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

SOURCES  := $(filter-out src/cli/main.c,$(wildcard src/*/*.c))
OBJECTS  := $(SOURCES:%.c=build/%.o)
TESTS    := $(patsubst tests/unit/%.c,build/tests/%,$(wildcard tests/unit/test_*.c))
BENCHES  := $(patsubst bench/%.c,build/bench/%,$(wildcard bench/*.c))
HEADERS  := $(wildcard include/*.h include/fibrilnet/*.h)

all: bin/fibrilnet $(TESTS) $(BENCHES)

build/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

build/libfibrilnet.a: $(OBJECTS)
	ar rcs $@ $^

bin/fibrilnet: build/src/cli/main.o build/libfibrilnet.a
	@mkdir -p bin
	$(CC) $(CFLAGS) $^ -o $@ $(LDLIBS)

build/tests/%: tests/unit/%.c $(wildcard tests/unit/*.h) build/libfibrilnet.a $(HEADERS)
	@mkdir -p build/tests
	$(CC) $(CFLAGS) -Itests/unit $< build/libfibrilnet.a -o $@ $(LDLIBS)

build/bench/%: bench/%.c build/libfibrilnet.a $(HEADERS)
	@mkdir -p build/bench
	$(CC) $(CFLAGS) $< build/libfibrilnet.a -o $@ $(LDLIBS)

test: all
	@tests/run

FORMATTED := $(wildcard src/*/*.c include/*.h include/fibrilnet/*.h tests/unit/*.c tests/unit/*.h bench/*.c)
format:
	clang-format -i $(FORMATTED)

# Fails, naming the files, when clang-format would change any (CI).
format-check:
	@clang-format --dry-run -Werror $(FORMATTED)

clean:
	rm -rf build bin

.PHONY: all test format format-check clean
