#!/bin/sh
# Runs a bare-metal Cortex-M ELF on qemu-system-arm with semihosting.
# Usage: qemu-semihost.sh MACHINE ELF [ARGS...]
# Exit status = the program's exit code (semihosting SYS_EXIT); 124 on timeout
# (QEMU_TIMEOUT seconds, default 60); 134 on a CPU lockup.
# Semihosting output (picolibc writes with SYS_WRITEC) goes to stdout.
m=$1; elf=$2; shift 2
set -- -M "$m" -display none -serial none -monitor none \
  -chardev stdio,id=semi -semihosting-config enable=on,target=native,chardev=semi \
  -kernel "$elf" ${1+-append "$*"}
exec timeout "${QEMU_TIMEOUT:-60}" qemu-system-arm "$@" </dev/null
