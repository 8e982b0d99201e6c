# Shared part of the bare-metal Cortex-M toolchains (picolibc, semihosting,
# run under qemu-system-arm). Included by cortex-m7.cmake and
# cortex-m3.cmake after they set STARCAL_CPU_FLAGS, STARCAL_RAM_BASE and
# STARCAL_QEMU_MACHINE.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# picolibc: its crt0 carries the vector table, FPU enable and fault handlers;
# --crt0=semihost makes main's return value the QEMU exit status. The specs
# are needed at compile time too (they add picolibc's -isystem).
set(_starcal_pico "--specs=picolibcpp.specs --oslib=semihost --crt0=semihost")
# -ffp-contract=off: no fused multiply-add contraction, so that float results
# are bit-identical to the host's; flight code must not depend on it.
set(_starcal_common "-ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_C_FLAGS_INIT   "${STARCAL_CPU_FLAGS} ${_starcal_pico} ${_starcal_common}")
set(CMAKE_CXX_FLAGS_INIT "${STARCAL_CPU_FLAGS} ${_starcal_pico} ${_starcal_common} -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${STARCAL_CPU_FLAGS}")
# Code and rodata in SSRAM1 at 0 (4 MiB); data, bss, heap, stack in the 16 MiB RAM.
set(CMAKE_EXE_LINKER_FLAGS_INIT
  "-Wl,--defsym=__flash=0x0 -Wl,--defsym=__flash_size=0x400000 -Wl,--defsym=__ram=${STARCAL_RAM_BASE} -Wl,--defsym=__ram_size=0x1000000 -Wl,--gc-sections")
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_LIST_DIR}/qemu-semihost.sh ${STARCAL_QEMU_MACHINE})

# Bare metal: never search the host for libraries or packages.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(STARCAL_BARE_METAL ON)
