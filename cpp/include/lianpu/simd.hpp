// Portable runtime dispatch for the hot loops.
//
// The wheel must run on any x86-64, so nothing is compiled with -march=native. Instead the
// few functions where the time goes are cloned by GCC/Clang for x86-64-v3 (AVX2 + FMA) and a
// baseline, and the loader picks one at start-up (ifunc). Elsewhere the macro is empty.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(LIANPU_NO_DISPATCH)
#define LIANPU_HOT __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define LIANPU_HOT
#endif

#if defined(__GNUC__)
#define LIANPU_INLINE inline __attribute__((always_inline))
#else
#define LIANPU_INLINE inline
#endif
