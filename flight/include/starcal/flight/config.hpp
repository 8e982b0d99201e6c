// Compiler-specific spellings used by the flight runtime, defined in one
// place. Every flight header that needs one includes this header; the names
// are part of the runtime's headers, so they stay defined for the includer
// (they all start with STARCAL_ and are empty on an unknown compiler).
#pragma once

// Hot-path helpers must inline into the per-star function (a call costs ~25
// instructions of the ~150 budget); the rare slow path must not.
#if defined(__GNUC__) || defined(__clang__)
#define STARCAL_HOT_INLINE inline __attribute__((always_inline))
#define STARCAL_COLD __attribute__((noinline, cold))
#else
#define STARCAL_HOT_INLINE inline
#define STARCAL_COLD
#endif

// Load-time work that must stay out of line (so that it does not use up the
// inlining budget of a unit that also holds the per-star path) but runs
// long enough per load to be optimised for speed, unlike STARCAL_COLD (the
// lookup-grid build).
#if defined(__GNUC__) || defined(__clang__)
#define STARCAL_OUT_OF_LINE __attribute__((noinline))
#else
#define STARCAL_OUT_OF_LINE
#endif

// Pointers that alias nothing else in the function (the frame batch's
// outputs): without it a compiler cannot vectorise the pass-1 loop.
#if defined(__GNUC__) || defined(__clang__)
#define STARCAL_RESTRICT __restrict__
#else
#define STARCAL_RESTRICT
#endif

// A loop that carries no dependence between iterations, which the compiler
// cannot prove through the table's gathers (the frame batch's pass 1).
#if defined(__clang__)
#define STARCAL_INDEPENDENT_LOOP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define STARCAL_INDEPENDENT_LOOP _Pragma("GCC ivdep")
#else
#define STARCAL_INDEPENDENT_LOOP
#endif
