#pragma once
// The pair loop's narrow phase (engine/dynamics/pair_loop.hpp): the listed pairs that overlap
// now, into s.touching, and a pair that separated loses its tangential history (ξ = 0).
//
// About half of the listed pairs touch, and which half is unpredictable, so the phase is
// branch-free: every pair's slot is written, and the count advances only past the touching ones.
// With AVX2 and FMA (the Release builds' x86-64-v3), four pairs at a time: their bodies'
// coordinates gathered, the four tests at once, and the touching ones packed to the front of
// the four slots by a permutation from a 16-entry table. Each lane does the scalar pair's
// operations, in the same order and with the same rounding (dx² + dy² is the same fused
// multiply-add that gcc makes of the scalar line), so the two paths agree bit for bit
// (tests/engine: PairLoop). The scalar pair does the tail, and the whole list elsewhere.
#include <cstdint>

#include "engine/lanes.hpp"
#include "engine/system.hpp"

namespace granular::engine {

namespace narrow_phase {

struct Arrays {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict radius;
  const std::int32_t* __restrict pi;
  const std::int32_t* __restrict pj;
  double* __restrict spring;
  std::int32_t* __restrict index;
  double* __restrict dx;
  double* __restrict dy;
  double* __restrict r2;
  double width, half_width;
};

// Pair k, written to slot `count`; returns the count past it when it touches.
template <bool Frictional>
inline std::size_t test_pair(const Arrays& a, std::size_t k, std::size_t count) {
  const int i = a.pi[k], j = a.pj[k];
  double dx = a.x[j] - a.x[i];
  dx = dx > a.half_width ? dx - a.width : (dx < -a.half_width ? dx + a.width : dx);
  const double dy = a.y[j] - a.y[i];
  const double reach = a.radius[i] + a.radius[j];
  const double r2 = dx * dx + dy * dy;
  const bool touching = r2 < reach * reach;
  // ξ × 0 or ξ × 1, a multiplication rather than a select: gcc turns the select into a branch.
  if constexpr (Frictional) a.spring[k] *= static_cast<double>(touching);
  // Written unconditionally, kept only when touching (the slot is reused otherwise).
  a.index[count] = static_cast<std::int32_t>(k);
  a.dx[count] = dx;
  a.dy[count] = dy;
  a.r2[count] = r2;
  return count + (touching ? 1 : 0);
}

#ifdef GRANULAR_LANES
// For each 4-bit mask of touching lanes, the lanes in order, touching ones first: as 32-bit
// element indices of a 4-double register (two per double) and of a 4-int register.
struct PackingTable {
  alignas(32) std::int32_t doubles[16][8];
  alignas(16) std::int32_t ints[16][4];
  constexpr PackingTable() : doubles{}, ints{} {
    for (int mask = 0; mask < 16; ++mask) {
      int slot = 0;
      for (int pass = 0; pass < 2; ++pass)
        for (int lane = 0; lane < 4; ++lane)
          if (((mask >> lane) & 1) == (pass == 0 ? 1 : 0)) {
            doubles[mask][2 * slot] = 2 * lane;
            doubles[mask][2 * slot + 1] = 2 * lane + 1;
            ints[mask][slot] = lane;
            ++slot;
          }
    }
  }
};
inline constexpr PackingTable kPacking{};

// base[index[0 … 3]], by four loads: faster here than AVX2's gather instruction.
inline __m256d gather(const double* __restrict base, const std::int32_t* __restrict index) {
  return _mm256_setr_pd(base[index[0]], base[index[1]], base[index[2]], base[index[3]]);
}

// Pairs k … k + 3, written to slots count … count + 3 (count ≤ k: inside the arrays).
template <bool Frictional>
inline std::size_t test_four_pairs(const Arrays& a, std::size_t k, std::size_t count) {
  const std::int32_t* i = a.pi + k;
  const std::int32_t* j = a.pj + k;
  const __m256d width = _mm256_set1_pd(a.width), half_width = _mm256_set1_pd(a.half_width);
  const __m256d minus_half_width = _mm256_set1_pd(-a.half_width);
  const __m256d raw_dx = _mm256_sub_pd(gather(a.x, j), gather(a.x, i));
  const __m256d beyond = _mm256_cmp_pd(raw_dx, half_width, _CMP_GT_OQ);
  const __m256d below = _mm256_cmp_pd(raw_dx, minus_half_width, _CMP_LT_OQ);
  const __m256d unless_beyond = _mm256_blendv_pd(raw_dx, _mm256_add_pd(raw_dx, width), below);
  const __m256d dx = _mm256_blendv_pd(unless_beyond, _mm256_sub_pd(raw_dx, width), beyond);
  const __m256d dy = _mm256_sub_pd(gather(a.y, j), gather(a.y, i));
  const __m256d reach = _mm256_add_pd(gather(a.radius, i), gather(a.radius, j));
  const __m256d r2 = _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
  const __m256d touching = _mm256_cmp_pd(r2, _mm256_mul_pd(reach, reach), _CMP_LT_OQ);
  if constexpr (Frictional) {
    const __m256d one_or_zero = _mm256_and_pd(touching, _mm256_set1_pd(1.0));
    _mm256_storeu_pd(a.spring + k, _mm256_mul_pd(_mm256_loadu_pd(a.spring + k), one_or_zero));
  }
  const int mask = _mm256_movemask_pd(touching);
  const __m256i order = _mm256_load_si256(reinterpret_cast<const __m256i*>(kPacking.doubles[mask]));
  const __m128i int_order = _mm_load_si128(reinterpret_cast<const __m128i*>(kPacking.ints[mask]));
  const __m128i pair =
      _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(k)), _mm_setr_epi32(0, 1, 2, 3));
  const auto pack = [&](__m256d v) {
    return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), order));
  };
  _mm_storeu_si128(reinterpret_cast<__m128i*>(a.index + count),
                   _mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps(pair), int_order)));
  _mm256_storeu_pd(a.dx + count, pack(dx));
  _mm256_storeu_pd(a.dy + count, pack(dy));
  _mm256_storeu_pd(a.r2 + count, pack(r2));
  return count + static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
}
#endif

}  // namespace narrow_phase

// The listed pairs that overlap now, into s.touching; a pair that separated gets ξ = 0.
template <bool Frictional>
void find_touching_pairs(System& s) {
  const Bodies& b = s.bodies;
  const std::size_t pairs = s.pairs.i.size();
  TouchingPairs& t = s.touching;
  t.resize(pairs);
  const narrow_phase::Arrays a{b.x.data(),       b.y.data(),        b.radius.data(),
                               s.pairs.i.data(), s.pairs.j.data(),  s.pairs.spring.data(),
                               t.pair.data(),    t.nx.data(),       t.ny.data(),
                               t.r.data(),       s.constants.width, 0.5 * s.constants.width};
  std::size_t count = 0, k = 0;
#ifdef GRANULAR_LANES
  for (; k + 4 <= pairs; k += 4) count = narrow_phase::test_four_pairs<Frictional>(a, k, count);
#endif
  for (; k < pairs; ++k) count = narrow_phase::test_pair<Frictional>(a, k, count);
  t.count = count;
}

}  // namespace granular::engine
