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
  double contact_ends = 0, sliding = 0;
  for (const Contact& c : contacts) {
    if (!(c.fn > 0)) continue;
    assert(is_free(c.i) && c.i < grains && c.j < grains);
    ++degree[static_cast<std::size_t>(c.i)];
    contact_ends += 1;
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

double distance_to_isostaticity(const ContactCounts& counts, bool frictional) {
  // δZ = 2D − Z (μp = 0);  δZ = D + 1 + ζ − Z (μp > 0), D = 2
  return frictional ? 3.0 + counts.zeta - counts.Z : 4.0 - counts.Z;
}

}  // namespace granular::engine::measure
