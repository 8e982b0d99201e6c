// Test-harness fix for PowerPC under QEMU 7.2 user mode (ppc-be preset only;
// linked into every test executable run under qemu-ppc: starcal_qemu_ppc_fixup()
// in tests/CMakeLists.txt).
//
// Debian 12's 32-bit PowerPC glibc (2.36) saves and sets the rounding mode in
// sin, cos, sincos, atan2, exp, ... with the ISA 3.0 forms of mffs
// (mffscrni, mffscrn, mffsce, mffsl: opcode 63, XO 583, selector != 0). On
// processors older than ISA 3.0 those encodings execute as plain mffs by
// design, but QEMU 7.2 raises an illegal-instruction exception for them on
// every 32-bit CPU model it has (none is ISA 3.0), so a test that calls sin()
// dies with SIGILL. The flight runtime itself calls none of these (only
// sqrt/ldexp); the test fixtures do (rotated synthetic meshes).
//
// This SIGILL handler performs what the instruction does: FRT <- FPSCR, and
// for the rounding-mode forms FPSCR.RN <- RN (mffsce also clears the
// exception enables), then resumes after it. Any other illegal instruction
// still terminates the process (default action re-raised).
#include <signal.h>
#include <ucontext.h>

#include <cstdint>
#include <cstring>

namespace {

void on_sigill(int sig, siginfo_t* info, void* ctx) {
  (void)info;
  auto* uc = static_cast<ucontext_t*>(ctx);
  mcontext_t* mc = uc->uc_mcontext.uc_regs;
  const auto* pc = reinterpret_cast<const std::uint32_t*>(mc->gregs[PT_NIP]);
  const std::uint32_t insn = *pc;
  const std::uint32_t sel = (insn >> 16) & 31u;
  if ((insn & 0xFC0007FEu) != 0xFC00048Eu || sel == 0u) {  // not an ISA 3.0 mffs form
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  std::uint64_t fpscr_word = 0;
  std::memcpy(&fpscr_word, &mc->fpregs.fpscr, sizeof fpscr_word);
  std::uint32_t fpscr = static_cast<std::uint32_t>(fpscr_word);  // low word holds FPSCR
  const std::uint32_t frt = (insn >> 21) & 31u;
  const std::uint64_t result = fpscr;  // FRT[32:63] = FPSCR
  std::uint32_t new_fpscr = fpscr;
  switch (sel) {
    case 1u:  // mffsce: clear VE OE UE ZE XE
      new_fpscr &= ~0xF8u;
      break;
    case 22u: {  // mffscrn FRT, FRB: RN <- FRB[62:63]
      std::uint64_t b = 0;
      std::memcpy(&b, &mc->fpregs.fpregs[(insn >> 11) & 31u], sizeof b);
      new_fpscr = (new_fpscr & ~3u) | static_cast<std::uint32_t>(b & 3u);
      break;
    }
    case 23u:  // mffscrni FRT, RM: RN <- RM (instruction bits 11..12)
      new_fpscr = (new_fpscr & ~3u) | ((insn >> 11) & 3u);
      break;
    default:  // mffsl (24), mffscdrn(i) (20, 21: decimal rounding, no binary effect)
      break;
  }
  std::memcpy(&mc->fpregs.fpregs[frt], &result, sizeof result);
  fpscr_word = (fpscr_word & 0xFFFFFFFF00000000ull) | new_fpscr;
  std::memcpy(&mc->fpregs.fpscr, &fpscr_word, sizeof fpscr_word);
  mc->gregs[PT_NIP] += 4u;
}

struct Install {
  Install() {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_sigill;
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGILL, &sa, nullptr);
  }
} install;

}  // namespace
