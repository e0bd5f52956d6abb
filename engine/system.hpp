#pragma once
// The dynamical state of the shear cell: hot per-body arrays (structure of arrays), the top
// wall as a rigid body, and the Verlet pair list with its contact springs.
//
// Body indices: free grains [0, N), bottom wall grains [N, N + n_bottom), top wall grains
// [N + n_bottom, bodies). Wall grains are glued (inverse mass 0); their positions follow the
// walls. Every pair has i < j, so i is always a free grain and wall–wall pairs never appear.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace granular::engine {

struct Bodies {
  std::vector<double> x, y;          // centre; x in [0, width)
  std::vector<double> vx, vy, omega; // velocity, angular velocity
  std::vector<double> fx, fy, torque;
  std::vector<double> radius, mass;
  std::vector<double> inverse_mass, inverse_inertia;  // 0 for wall grains
  // Σ v_x dt of each free grain since it was last zeroed: its unwrapped x displacement, kept only
  // while MeasureParameters::gamma_displacement measures (sized to N then, empty otherwise, so
  // that a run without it steps, renumbers and checkpoints as before). Not in resize() nor in
  // the positional fields; checkpointed under its own key when asked for.
  std::vector<double> x_travel;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &inverse_mass,
                    &inverse_inertia})
      v->assign(n, 0.0);
  }
};

// The top wall: rigid, imposed x velocity, y from M_w Ÿ = F_y − P W (the inertial wall), or,
// with a feedback coefficient ζ_w > 0 (wall_control pressure_feedback, from the start of shear),
// without inertia: v_y = (F_y − P W)/(ζ_w + c) each step (engine/dynamics/wall_feedback.hpp).
struct TopWall {
  double y = 0;            // centre line of its grains
  double vy = 0;
  double x_shift = 0;      // displacement along x since the cell was built (unwrapped)
  double vx = 0;           // imposed V
  double mass = 0;         // M_w
  double force_x = 0, force_y = 0;  // from the grains, this step
  double drag = 0;         // viscous coefficient c of the wall's y motion
  // ζ_w of the pressure-feedback wall; 0: the inertial wall. Checkpointed under its own key
  // ("top.feedback", engine/run/state_fields.hpp), not in the wall's positional fields, so that
  // the states and packings stored before it read as they were (an inertial wall).
  double feedback = 0;
};

struct BottomWall {
  double y = 0;
  double force_x = 0, force_y = 0;
};

// Verlet list: pairs within r_i + r_j + skin at the last rebuild, sorted by (i, j).
struct PairList {
  std::vector<std::int32_t> i, j;
  std::vector<double> damping;  // γ_n of the pair, from its reduced mass
  std::vector<double> spring;   // tangential spring ξ (0 when not touching or μp = 0)
  std::vector<double> x_at_build, y_at_build;  // per body, for the skin criterion
  double top_shift_at_build = 0, top_y_at_build = 0;
  // Σ over the steps since the build of the largest body speed × dt: no body can have moved
  // farther, so the exact skin check is needed only once this exceeds skin/2.
  double displacement_bound = 0;
  std::uint64_t rebuilds = 0;
};

// Per-body sums of the non-stored contact forces of the last step (scratch for the energy
// ledger, recomputed every accounting step, not part of the state). Interleaved, x then y of
// each body side by side: the pair loop adds a contact's two components as one 2-lane operation
// (the same two additions), one address stream instead of two.
struct DissipativeForces {
  std::vector<double> xy;  // x of body b at 2b, y at 2b + 1
  // resize then fill with the literal 0.0, which gcc turns into memset (assign's fill is a loop)
  void clear(int bodies) {
    xy.resize(2 * static_cast<std::size_t>(bodies));
    std::fill(xy.begin(), xy.end(), 0.0);
  }
  double x(int body) const { return xy[2 * static_cast<std::size_t>(body)]; }
  double y(int body) const { return xy[2 * static_cast<std::size_t>(body) + 1]; }
};

// The listed pairs that overlap at this step, with their geometry (scratch of the pair loop,
// rebuilt every step, not part of the state). Sized to the pair list; the first `count` are used.
// The narrow phase writes r_j − r_i and its square length; the normals pass turns them, in
// place, into the unit normal n (i -> j) and the distance r: one set of arrays to stream, not two.
struct TouchingPairs {
  std::vector<std::int32_t> pair;  // index into PairList
  std::vector<double> nx, ny;      // r_j − r_i (nearest image), then n
  std::vector<double> r;           // |r_j − r_i|², then |r_j − r_i|
  std::size_t count = 0;
  void resize(std::size_t pairs) {
    if (pair.size() >= pairs) return;
    pair.resize(pairs);
    for (auto* v : {&nx, &ny, &r}) v->resize(pairs);
  }
};

struct Constants {
  int grains = 0, bottom_grains = 0, top_grains = 0;
  double width = 0;
  double kn = 0, kt = 0, friction = 0, zeta = 0, dt = 0;
  double pressure = 1.0;
  double skin = 0.3;
  double max_radius = 0;
  double overlap_limit = 0.5;  // instability when δ > overlap_limit × the smaller radius
};

struct System {
  Constants constants;
  Bodies bodies;
  std::vector<double> top_wall_x0;  // x of each top wall grain at x_shift = 0
  TopWall top;
  BottomWall bottom;
  PairList pairs;
  double time = 0;
  DissipativeForces dissipative;
  TouchingPairs touching;

  int grains() const { return constants.grains; }
  int first_top() const { return constants.grains + constants.bottom_grains; }
  int body_count() const { return first_top() + constants.top_grains; }
  double height() const { return top.y - bottom.y; }
};

// x − width·round(x/width): the periodic image nearest to zero.
inline double nearest_image(double dx, double width) {
  if (dx > 0.5 * width) return dx - width;
  if (dx < -0.5 * width) return dx + width;
  return dx;
}

inline double wrap(double x, double width) {
  if (x >= width) return x - width;
  if (x < 0.0) return x + width;
  return x;
}

}  // namespace granular::engine
