#pragma once
// Four doubles as one AVX register (GCC's vector extension), for the loops over the grains that
// gcc does not vectorize by itself (the drift, the recorded step's second half kick) and for the
// pair loop's four-contact lanes: each operation is the scalar one, lane by lane. Loads and
// stores are memcpy in place, never a function taking or returning Lanes by value where the
// target lacks AVX: that ABI depends on -march (gcc's -Wpsabi, an error in the sanitizers'
// build, which has no -march). The functions of Lanes below exist only with AVX2 and FMA.
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define GRANULAR_LANES 1
#endif

namespace granular::engine {

using Lanes = double __attribute__((vector_size(4 * sizeof(double))));
using LaneIndex = long long __attribute__((vector_size(4 * sizeof(long long))));
inline constexpr int kLanes = 4;

// a b + c. With FMA, rounded once: the fused multiply-add that gcc makes of a scalar line
// `a * b + c`, written out where the pair loop's lanes must round as its scalar contacts did
// (which of two products gcc fuses is its choice, and it chooses differently for vectors).
// Without FMA, as gcc compiles the line there.
inline double fused_multiply_add(double a, double b, double c) {
#ifdef __FMA__
  return __builtin_fma(a, b, c);
#else
  return a * b + c;
#endif
}

// std::max and std::min, as one expression for a double and for lanes (lane by lane, the same
// result for NaN and signed zeros).
template <class T>
T larger(const T& a, const T& b) {
  return a < b ? b : a;
}
template <class T>
T smaller(const T& a, const T& b) {
  return b < a ? b : a;
}

// v as a T: the double itself, or v in every lane.
template <class T>
T splat(double v);
template <>
inline double splat<double>(double v) {
  return v;
}

#ifdef GRANULAR_LANES
inline Lanes fused_multiply_add(const Lanes& a, const Lanes& b, const Lanes& c) {
  return _mm256_fmadd_pd(a, b, c);
}
template <>
inline Lanes splat<Lanes>(double v) {
  return Lanes{v, v, v, v};
}
#endif

}  // namespace granular::engine
