#!/bin/sh
# Runs a bare-metal Cortex-M ELF on qemu-system-arm with semihosting, like
# qemu-semihost.sh, with `-icount shift=0`: virtual time advances one
# nanosecond per guest instruction, so SysTick counts instructions
# deterministically (one tick per 40 instructions on the 25 MHz MPS2 boards).
# Usage: qemu-icount.sh MACHINE ELF [ARGS...]
# Exit status = the program's exit code; 124 on timeout (QEMU_TIMEOUT seconds,
# default 120).
m=$1; elf=$2; shift 2
set -- -M "$m" -icount shift=0 -display none -serial none -monitor none \
  -chardev stdio,id=semi -semihosting-config enable=on,target=native,chardev=semi \
  -kernel "$elf" ${1+-append "$*"}
exec timeout "${QEMU_TIMEOUT:-120}" qemu-system-arm "$@" </dev/null
