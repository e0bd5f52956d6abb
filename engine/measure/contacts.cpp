#include "engine/measure/contacts.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <vector>

namespace granular::engine::measure {
namespace {

bool is_free(int grain) { return grain >= 0; }

}  // namespace

int rattler_threshold(bool frictional) { return frictional ? 2 : 3; }

ContactCounts count_contacts(int grains, std::span<const Contact> contacts, bool frictional) {
  assert(grains > 0);
  ContactCounts counts;
  std::vector<int> degree(static_cast<std::size_t>(grains), 0);
  double contact_ends = 0, sliding = 0, touching = 0;
  for (const Contact& c : contacts) {
    if (!(c.fn > 0)) continue;
    assert(is_free(c.i) && c.i < grains && c.j < grains);
    ++degree[static_cast<std::size_t>(c.i)];
    contact_ends += 1;
    touching += 1;
    if (is_free(c.j)) {
      ++degree[static_cast<std::size_t>(c.j)];
      contact_ends += 1;
    }
    if (c.sliding) sliding += 1;
  }
  // Z = (2 N_gg + N_gw) / N: the contact ends that belong to free grains, per free grain
  counts.Z = contact_ends / grains;
  // ζ = N_sliding / N
  counts.zeta = sliding / grains;
  // ζ_fraction = N_sliding / (N_gg + N_gw)
  counts.zeta_fraction = touching > 0 ? sliding / touching : std::numeric_limits<double>::quiet_NaN();

  // Iterative rattler removal: removing a grain lowers its partners' degrees, which may make
  // them rattlers in turn.
  const int threshold = rattler_threshold(frictional);
  std::vector<bool> removed(static_cast<std::size_t>(grains), false);
  bool changed = true;
  while (changed) {
    changed = false;
    for (int g = 0; g < grains; ++g) {
      if (removed[g] || degree[g] >= threshold) continue;
      removed[g] = true;
      changed = true;
      ++counts.rattlers;
    }
    if (!changed) break;
    std::fill(degree.begin(), degree.end(), 0);
    for (const Contact& c : contacts) {
      if (!(c.fn > 0) || removed[c.i]) continue;
      if (!is_free(c.j)) {
        ++degree[c.i];
      } else if (!removed[c.j]) {
        ++degree[c.i];
        ++degree[c.j];
      }
    }
  }
  double kept_ends = 0;
  for (int g = 0; g < grains; ++g)
    if (!removed[g]) kept_ends += degree[g];
  const int kept = grains - counts.rattlers;
  // Z_nr = (2 N_gg' + N_gw') / N' over the N' grains that are not rattlers; undefined if N' = 0
  counts.Z_nr = kept > 0 ? kept_ends / kept : std::numeric_limits<double>::quiet_NaN();
  counts.non_rattler_fraction = static_cast<double>(kept) / grains;
  return counts;
}

std::vector<bool> non_rattlers(int grains, std::span<const Contact> contacts, bool frictional) {
  std::vector<int> degree(static_cast<std::size_t>(grains), 0);
  std::vector<bool> kept(static_cast<std::size_t>(grains), true);
  const int threshold = rattler_threshold(frictional);
  bool changed = true;
  while (changed) {
    std::fill(degree.begin(), degree.end(), 0);
    for (const Contact& c : contacts) {
      if (!(c.fn > 0) || !kept[c.i]) continue;
      if (!is_free(c.j)) {
        ++degree[c.i];
      } else if (kept[c.j]) {
        ++degree[c.i];
        ++degree[c.j];
      }
    }
    changed = false;
    for (int g = 0; g < grains; ++g) {
      if (kept[g] && degree[g] < threshold) {
        kept[g] = false;
        changed = true;
      }
    }
  }
  return kept;
}

SetCounts count_set(const std::vector<bool>& in_set, const std::vector<bool>& keep, std::span<const Contact> contacts,
                    bool frictional) {
  assert(in_set.size() == keep.size());
  double ends = 0, sliding_ends = 0, members = 0;
  for (std::size_t g = 0; g < in_set.size(); ++g) members += (in_set[g] && keep[g]) ? 1 : 0;
  for (const Contact& c : contacts) {
    if (!(c.fn > 0) || !keep[c.i]) continue;
    const bool wall = !is_free(c.j);
    if (!wall && !keep[c.j]) continue;
    // Ends in the set: both for a wall contact of a set grain, one per set grain otherwise.
    const double at_set = wall ? (in_set[c.i] ? 2.0 : 0.0) : double(in_set[c.i]) + double(in_set[c.j]);
    ends += at_set;
    if (c.sliding) sliding_ends += at_set;
  }
  SetCounts out;
  const std::size_t grains = in_set.size();
  out.fraction = grains > 0 ? members / double(grains) : 0.0;
  if (!(members > 0)) {
    out.Z = out.zeta = out.dZ = std::numeric_limits<double>::quiet_NaN();
    out.zeta_fraction = out.dZ_zeta_fraction = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // Z = ends/N_set, ζ = sliding ends/(2 N_set)
  out.Z = ends / members;
  out.zeta = sliding_ends / (2 * members);
  // δZ = 2D − Z (μp = 0);  δZ = D + 1 + ζ − Z (μp > 0), D = 2
  out.dZ = frictional ? 3.0 + out.zeta - out.Z : 4.0 - out.Z;
  // The seed: "ζ the fraction of sliding contacts", here the set's share of sliding ends
  out.zeta_fraction = ends > 0 ? sliding_ends / ends : std::numeric_limits<double>::quiet_NaN();
  // δZ = D + 1 + ζ − Z with that ζ (μp > 0), 2D − Z (μp = 0)
  out.dZ_zeta_fraction = maxwell_distance(out.Z, out.zeta_fraction, frictional);
  return out;
}

double distance_to_isostaticity(const ContactCounts& counts, bool frictional) {
  // δZ = 2D − Z (μp = 0);  δZ = D + 1 + ζ − Z (μp > 0), D = 2
  return frictional ? 3.0 + counts.zeta - counts.Z : 4.0 - counts.Z;
}

double distance_to_isostaticity_zeta_fraction(const ContactCounts& counts, bool frictional) {
  // The seed: "δZ = 2D − Z when μp = 0, D + 1 + ζ − Z when μp > 0, where D is the space
  // dimension (here D = 2) and ζ the fraction of sliding contacts"
  return maxwell_distance(counts.Z, counts.zeta_fraction, frictional);
}

double maxwell_distance(double Z, double zeta, bool frictional) {
  // δZ = 2D − Z (μp = 0);  δZ = D + 1 + ζ − Z (μp > 0), D = 2
  return frictional ? 3.0 + zeta - Z : 4.0 - Z;
}

}  // namespace granular::engine::measure
