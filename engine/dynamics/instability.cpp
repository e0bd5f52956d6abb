#include "engine/dynamics/instability.hpp"

#include <cmath>
#include <sstream>

namespace granular::engine {
namespace {

std::string where(const StabilityContext& c) {
  std::ostringstream out;
  out << "S=" << c.stiffness << ", strain " << c.strain;
  return out.str();
}

}  // namespace

std::optional<std::string> find_instability(const System& s, const StabilityContext& context) {
  const Bodies& b = s.bodies;
  for (int i = 0; i < s.grains(); ++i) {
    if (!std::isfinite(b.x[i]) || !std::isfinite(b.y[i]) || !std::isfinite(b.vx[i]) || !std::isfinite(b.vy[i]) ||
        !std::isfinite(b.omega[i])) {
      std::ostringstream out;
      out << "grain " << i << " has a non-finite position or velocity at " << where(context)
          << ": the integration blew up; lower --dt-fraction or raise S";
      return out.str();
    }
  }
  if (!std::isfinite(s.top.y) || !std::isfinite(s.top.vy)) {
    return "the top wall has a non-finite position or velocity at " + where(context) +
           ": the pressure control blew up; lower --dt-fraction";
  }
  const double height = s.height();
  if (height > 2.0 * context.built_height || height < context.built_height / 3.0) {
    std::ostringstream out;
    out << "the top wall ran away: H = " << height << " (built at " << context.built_height << ") at "
        << where(context) << "; lower --dt-fraction, raise wall_mass_ratio or raise S";
    return out.str();
  }
  for (int i = 0; i < s.grains(); ++i) {
    if (b.y[i] < s.bottom.y || b.y[i] > s.top.y) {
      std::ostringstream out;
      out << "grain " << i << " left the cell (y = " << b.y[i] << ", walls at " << s.bottom.y << " and " << s.top.y
          << ") at " << where(context) << ": it passed through a wall; lower --dt-fraction or raise S";
      return out.str();
    }
  }
  return std::nullopt;
}

std::string overlap_message(const System& s, const StabilityContext& context) {
  const Bodies& b = s.bodies;
  double worst = 0;
  for (std::size_t k = 0; k < s.pairs.i.size(); ++k) {
    const int i = s.pairs.i[k], j = s.pairs.j[k];
    const double dx = nearest_image(b.x[j] - b.x[i], s.constants.width), dy = b.y[j] - b.y[i];
    const double overlap = b.radius[i] + b.radius[j] - std::sqrt(dx * dx + dy * dy);
    worst = std::max(worst, overlap / std::min(b.radius[i], b.radius[j]));
  }
  std::ostringstream out;
  out.precision(2);
  out << "overlap " << worst << " r beyond the validity bound overlap_limit " << s.constants.overlap_limit
      << " r (of the smaller grain) at " << where(context)
      << ": the linear contact law is outside its range, the grains too soft for this flow (or dt too long); "
         "raise S, lower I or --dt-fraction, or accept deeper overlaps with --overlap-limit (<= 1)";
  return out.str();
}

}  // namespace granular::engine
