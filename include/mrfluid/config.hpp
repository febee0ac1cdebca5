// The only place in mrfluid that defines macros (all named MRFLUID_*).
#pragma once

#if !defined(__cplusplus) || __cplusplus < 202002L
#error "mrfluid needs C++20 (compile with -std=c++20 or link mrfluid::mrfluid, which sets it)"
#endif

// Inline hint for the small evaluators called from hot loops.
#if defined(__GNUC__) || defined(__clang__)
#define MRFLUID_ALWAYS_INLINE inline __attribute__((always_inline))
#define MRFLUID_RESTRICT __restrict__
#else
#define MRFLUID_ALWAYS_INLINE inline
#define MRFLUID_RESTRICT
#endif
