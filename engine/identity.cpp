#include "engine/identity.hpp"

#include <charconv>
#include <cstdint>

#include "engine/preparation.hpp"
#include "engine/version.hpp"

namespace granular::engine {

namespace {

void append(std::string& text, const char* key, double value) {
  // −0 and +0 are the same physical parameter: one identity. (x + 0.0 turns −0 into +0.)
  value += 0.0;
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  text.append(key).append("=").append(buffer, end).append(";");
}

void append(std::string& text, const char* key, std::uint64_t value) {
  char buffer[24];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  text.append(key).append("=").append(buffer, end).append(";");
}

// Every parameter of the identity in canonical order, each with whether the preparation of a
// packing reads it (engine/preparation.hpp): visit(key, value, prepares).
template <class Visit>
void for_each_identity_field(const RunParameters& p, Visit&& visit) {
  visit("S", p.point.stiffness, true);
  visit("I", p.point.inertial_number, false);
  visit("mu_p", p.point.friction, true);
  visit("grains", static_cast<std::uint64_t>(p.system.grains), true);
  visit("height", p.system.height, true);
  visit("polydispersity", p.system.polydispersity, true);
  visit("restitution", p.system.restitution, true);
  visit("kt_over_kn", p.system.kt_over_kn, true);
  visit("seed", p.system.seed, true);
  visit("dt_fraction", p.system.dt_fraction, true);
  visit("bulk_margin", p.system.bulk_margin, false);
  visit("wall_mass_ratio", p.system.wall_mass_ratio, true);
  visit("transient_strain", p.convergence.transient_strain, false);
  visit("min_strain", p.convergence.min_strain, false);
  visit("rel_tol", p.convergence.rel_tol, false);
  visit("sample_strain", p.measure.sample_strain, false);
  visit("gamma_pdf", static_cast<std::uint64_t>(p.measure.gamma_pdf ? 1 : 0), false);
}

// kEngineVersion then the fields `keep(prepares)` selects.
template <class Keep>
std::string text_of(const RunParameters& p, Keep keep) {
  std::string text = std::string(kEngineVersion) + ";";
  for_each_identity_field(p, [&](const char* key, auto value, bool prepares) {
    if (keep(prepares)) append(text, key, value);
  });
  return text;
}

}  // namespace

std::string canonical_text(const RunParameters& p) {
  return text_of(p, [](bool) { return true; });
}

std::string preparation_text(const RunParameters& p) {
  return text_of(p, [](bool prepares) { return prepares; });
}

std::string run_identity(const RunParameters& parameters) {
  // FNV-1a 64: h = (h XOR byte) × 1099511628211, from the offset basis 14695981039346656037.
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : canonical_text(parameters)) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) id[static_cast<std::size_t>(i)] = kHex[hash & 0xf];
  return id;
}

}  // namespace granular::engine
