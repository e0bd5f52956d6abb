#pragma once
// Four doubles as one AVX register (GCC's vector extension), for the loops over the grains that
// gcc does not vectorize by itself (the drift, the recorded step's second half kick): each
// operation is the scalar one, lane by lane. Loads and stores are memcpy in place, never a
// function taking or returning Lanes by value: that ABI depends on -march (gcc's -Wpsabi, an
// error in the sanitizers' build, which has no -march).
namespace granular::engine {

using Lanes = double __attribute__((vector_size(4 * sizeof(double))));
using LaneIndex = long long __attribute__((vector_size(4 * sizeof(long long))));
inline constexpr int kLanes = 4;

}  // namespace granular::engine
