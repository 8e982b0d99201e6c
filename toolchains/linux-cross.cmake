# Shared part of the Linux user-mode cross toolchains (Debian cross g++ and
# qemu-user). Included after STARCAL_TRIPLE, STARCAL_PROCESSOR and
# STARCAL_QEMU_USER are set.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${STARCAL_PROCESSOR})
set(CMAKE_C_COMPILER ${STARCAL_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${STARCAL_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${STARCAL_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# -ffp-contract=off: PowerPC and AArch64 have fused multiply-add and GCC
# contracts a*b+c by default in C++ (even with -std=c++17); x86-64 at the
# baseline ISA has no FMA. Off everywhere, float results are bit-identical.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CROSSCOMPILING_EMULATOR ${STARCAL_QEMU_USER} -L /usr/${STARCAL_TRIPLE})
