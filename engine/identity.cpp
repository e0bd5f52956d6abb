#include "engine/identity.hpp"

#include <charconv>
#include <cstdint>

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

}  // namespace

std::string canonical_text(const RunParameters& p) {
  std::string text = std::string(kEngineVersion) + ";";
  append(text, "S", p.point.stiffness);
  append(text, "I", p.point.inertial_number);
  append(text, "mu_p", p.point.friction);
  append(text, "grains", static_cast<std::uint64_t>(p.system.grains));
  append(text, "height", p.system.height);
  append(text, "polydispersity", p.system.polydispersity);
  append(text, "restitution", p.system.restitution);
  append(text, "kt_over_kn", p.system.kt_over_kn);
  append(text, "seed", p.system.seed);
  append(text, "dt_fraction", p.system.dt_fraction);
  append(text, "bulk_margin", p.system.bulk_margin);
  append(text, "wall_mass_ratio", p.system.wall_mass_ratio);
  append(text, "overlap_limit", p.system.overlap_limit);
  append(text, "transient_strain", p.convergence.transient_strain);
  append(text, "max_transient_strain", p.convergence.max_transient_strain);
  append(text, "min_strain", p.convergence.min_strain);
  append(text, "rel_tol", p.convergence.rel_tol);
  append(text, "sample_strain", p.measure.sample_strain);
  append(text, "gamma_pdf", static_cast<std::uint64_t>(p.measure.gamma_pdf ? 1 : 0));
  return text;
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
