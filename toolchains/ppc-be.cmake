# 32-bit big-endian PowerPC Linux (RAD750-class), run under qemu-ppc.
set(STARCAL_TRIPLE powerpc-linux-gnu)
set(STARCAL_PROCESSOR powerpc)
set(STARCAL_QEMU_USER qemu-ppc)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
