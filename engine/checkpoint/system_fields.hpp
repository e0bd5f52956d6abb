#pragma once
// The field lists of the dynamical state for engine/checkpoint/archive.hpp. Every field that
// can influence a later step is listed; a field missing here breaks bit-identical restore
// (tests/engine/checkpoint_test.cpp).
#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/rng.hpp"
#include "engine/system.hpp"

namespace granular::engine {

template <class A> void serialize_value(A& a, Constants& c) {
  a(c.grains); a(c.bottom_grains); a(c.top_grains); a(c.width); a(c.kn); a(c.kt); a(c.friction);
  a(c.zeta); a(c.dt); a(c.pressure); a(c.skin); a(c.max_radius); a(c.overlap_limit);
}
template <class A> void serialize_value(A& a, Bodies& b) {
  a(b.x); a(b.y); a(b.vx); a(b.vy); a(b.omega); a(b.fx); a(b.fy); a(b.torque); a(b.radius); a(b.mass);
  a(b.inverse_mass); a(b.inverse_inertia);
}
template <class A> void serialize_value(A& a, TopWall& w) {
  a(w.y); a(w.vy); a(w.x_shift); a(w.vx); a(w.mass); a(w.force_x); a(w.force_y); a(w.drag);
}
template <class A> void serialize_value(A& a, BottomWall& w) { a(w.y); a(w.force_x); a(w.force_y); }
template <class A> void serialize_value(A& a, PairList& p) {
  a(p.i); a(p.j); a(p.damping); a(p.spring); a(p.x_at_build); a(p.y_at_build); a(p.top_shift_at_build);
  a(p.top_y_at_build); a(p.displacement_bound); a(p.rebuilds);
}
template <class A> void serialize_value(A& a, System& s) {
  a(s.constants); a(s.bodies); a(s.top_wall_x0); a(s.top); a(s.bottom); a(s.pairs); a(s.time);
}
template <class A> void serialize_value(A& a, Random& r) { for (auto& word : r.state) a(word); }
// The run parameters and the time series are written by name (engine/run/state_fields.hpp).

namespace measure {
template <class A> void serialize_value(A& a, VelocityProfile& p) {
  a(p.y0); a(p.bin_width); a(p.mean_vx); a(p.count);
}
template <class A> void serialize_value(A& a, GammaAccumulator& g) {
  a(g.log10_min); a(g.log10_max); a(g.bins_per_decade); a(g.counts); a(g.below); a(g.above);
  a(g.samples); a(g.sum); a(g.sum_squares);
}
template <class A> void serialize_value(A& a, AbsoluteGammaSums& g) {
  a(g.values); a(g.sum); a(g.sum_squares); a(g.snapshots); a(g.rate_sum);
}
}  // namespace measure

}  // namespace granular::engine
