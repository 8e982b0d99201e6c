# ARM Cortex-M7 with double-precision FPU (FPv5-D16), bare metal, picolibc.
# Runs on QEMU mps2-an500 (RAM 0x60000000, 16 MiB) through qemu-semihost.sh.
set(STARCAL_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(STARCAL_RAM_BASE 0x60000000)
set(STARCAL_QEMU_MACHINE mps2-an500)
set(STARCAL_FIRMWARE_TARGET cortex-m7)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-picolibc.cmake)
