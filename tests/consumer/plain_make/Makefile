# The C golden program (tests/firmware/c_api_golden.c) built without CMake:
# what a firmware Makefile needs to compile starcal's C interface. Run by the
# ctest consumer.plain_make:
#   make -f Makefile STARCAL=<starcal source tree> OUT=<build folder>
# Everything starcal needs is here:
#   - the ONE C++ source flight/src/starcal_c.cpp, as C++17 without
#     exceptions and RTTI (no heap, no static constructors);
#   - -ffp-contract=off for it AND for any C or C++ file that uses the
#     header-only runtime (bit-identical float answers; docs/conventions.md);
#   - -DSTARCAL_C_CAPACITY=N (10, 16 or 32), the same for every file;
#   - include paths flight/include and common/include;
#   - linked by the C compiler with -lm (the object needs no C++ library).
STARCAL ?= ../../..
OUT ?= .
CC ?= cc
CXX ?= c++
CAPACITY ?= 16

STARCAL_DEFS := -DSTARCAL_C_CAPACITY=$(CAPACITY)
STARCAL_INC := -I$(STARCAL)/flight/include -I$(STARCAL)/common/include
STARCAL_CXXFLAGS := -std=c++17 -O2 -fno-exceptions -fno-rtti -ffp-contract=off -Wall -Wextra -Werror
APP_CFLAGS := -std=c99 -pedantic -O2 -ffp-contract=off -Wall -Wextra -Werror \
  -DSTARCAL_GOLDEN_F64=1 -DSTARCAL_GOLDEN_F32=1 -DSTARCAL_GOLDEN_FIXED=1 -I$(STARCAL)/tests/firmware

$(OUT)/c_api_golden: $(OUT)/starcal_c.o $(OUT)/c_api_golden.o
	$(CC) -o $@ $(OUT)/c_api_golden.o $(OUT)/starcal_c.o -lm

$(OUT)/starcal_c.o: $(STARCAL)/flight/src/starcal_c.cpp
	$(CXX) $(STARCAL_CXXFLAGS) $(STARCAL_DEFS) $(STARCAL_INC) -c $< -o $@

$(OUT)/c_api_golden.o: $(STARCAL)/tests/firmware/c_api_golden.c
	$(CC) $(APP_CFLAGS) $(STARCAL_DEFS) $(STARCAL_INC) -c $< -o $@
