# ARM Cortex-M3, no FPU (soft float: the runtime's fixed-point path), bare
# metal, picolibc. Runs on QEMU mps2-an385 (RAM 0x21000000, 16 MiB).
set(STARCAL_CPU_FLAGS "-mcpu=cortex-m3 -mfloat-abi=soft -mthumb")
set(STARCAL_RAM_BASE 0x21000000)
set(STARCAL_QEMU_MACHINE mps2-an385)
set(STARCAL_FIRMWARE_TARGET cortex-m3)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-picolibc.cmake)
