# AArch64 Linux, run under qemu-aarch64.
set(STARCAL_TRIPLE aarch64-linux-gnu)
set(STARCAL_PROCESSOR aarch64)
set(STARCAL_QEMU_USER qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
