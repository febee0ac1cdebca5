// The only place in mrfluid that defines macros (all named MRFLUID_*).
#pragma once

#if !defined(__cplusplus) || __cplusplus < 202002L
#error "mrfluid needs C++20 (compile with -std=c++20 or link mrfluid::mrfluid, which sets it)"
#endif

// Inline hint for the small evaluators called from hot loops.
// MRFLUID_LAMBDA_INLINE goes after a lambda's parameter list.
#if defined(__GNUC__) || defined(__clang__)
#define MRFLUID_ALWAYS_INLINE inline __attribute__((always_inline))
#define MRFLUID_LAMBDA_INLINE __attribute__((always_inline))
#define MRFLUID_RESTRICT __restrict__
#else
#define MRFLUID_ALWAYS_INLINE inline
#define MRFLUID_LAMBDA_INLINE
#define MRFLUID_RESTRICT
#endif

namespace mrfluid {
/// The value a running sum starts from in the hot kernels: -0.0 is the exact identity of IEEE
/// addition (-0.0 + x == x for every x), so the compiler drops the first addition; 0.0 is not
/// (0.0 + -0.0 == +0.0), so `s = 0; s += x` costs a real add per sum without -ffast-math.
template <class Real>
inline constexpr Real sum_start = Real(-0.0);
}  // namespace mrfluid
