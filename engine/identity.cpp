#include "engine/identity.hpp"

#include <charconv>
#include <cstdint>

#include <type_traits>
#include <variant>

#include "engine/schema/parameter_fields.hpp"
#include "engine/version.hpp"

namespace granular::engine {

namespace {

void append(std::string& text, std::string_view key, double value) {
  // −0 and +0 are the same physical parameter: one identity. (x + 0.0 turns −0 into +0.)
  value += 0.0;
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  text.append(key).append("=").append(buffer, end).append(";");
}

void append(std::string& text, std::string_view key, std::uint64_t value) {
  char buffer[24];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  text.append(key).append("=").append(buffer, end).append(";");
}

// Fields added to the table after runs were stored with this engine: they enter the text only
// when set (not 0), so that every run stored before keeps its identity.
bool left_out_while_zero(const schema::ParameterField& field, const RunParameters& p) {
  return field.name == "stopping_statistics" && schema::value_of(field, p) == 0;
}

// "key=value;" for every field of the table that `included` selects, in the table's order.
template <class Included>
std::string field_text(const RunParameters& p, Included included) {
  std::string text = std::string(kEngineVersion) + ";";
  for (const schema::ParameterField& field : schema::parameter_fields()) {
    if (!included(field) || left_out_while_zero(field, p)) continue;
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, double>)
            append(text, field.name, *member);
          else
            append(text, field.name, static_cast<std::uint64_t>(*member));
        },
        field.member(const_cast<RunParameters&>(p)));
  }
  return text;
}

// 16 lower-case hex digits of FNV-1a 64.
std::string hex_hash(const std::string& text) {
  // FNV-1a 64: h = (h XOR byte) × 1099511628211, from the offset basis 14695981039346656037.
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) id[static_cast<std::size_t>(i)] = kHex[hash & 0xf];
  return id;
}

}  // namespace

std::string canonical_text(const RunParameters& p) {
  return field_text(p, [](const schema::ParameterField& field) { return field.identity; });
}

std::string preparation_text(const RunParameters& p) {
  return field_text(p, [](const schema::ParameterField& field) { return field.preparation; });
}

std::string run_identity(const RunParameters& parameters) { return hex_hash(canonical_text(parameters)); }

std::string warm_start_identity(const RunParameters& parameters, const std::string& source_run_id,
                                double source_max_strain) {
  std::string text = canonical_text(parameters);
  text.append("warm_start_from=").append(source_run_id).append(";");
  append(text, "source_max_strain", source_max_strain);
  return hex_hash(text);
}

}  // namespace granular::engine
