#include "engine/identity.hpp"

#include <charconv>
#include <cstdint>

#include <type_traits>
#include <variant>

#include "engine/hash.hpp"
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

// "key=value;" for every field of the table that `included` selects, in the table's order.
template <class Included>
std::string field_text(const RunParameters& p, Included included) {
  std::string text = std::string(kEngineVersion) + ";";
  for (const schema::ParameterField& field : schema::parameter_fields()) {
    // Fields added to the table after runs were stored with this engine (ParameterField::
    // only_when_set) enter the text only when set, so that every run stored before keeps its id.
    if (!included(field) || schema::left_out_at_default(field, p)) continue;
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, double>)
            append(text, field.name, *member);
          else
            append(text, field.name, static_cast<std::uint64_t>(*member));
        },
        field.const_member(p));
  }
  return text;
}

}  // namespace

std::string canonical_text(const RunParameters& p) {
  return field_text(p, [](const schema::ParameterField& field) { return field.identity; });
}

std::string preparation_text(const RunParameters& p) {
  return field_text(p, [](const schema::ParameterField& field) { return field.preparation; });
}

std::string run_identity(const RunParameters& parameters) { return hex16(fnv1a(canonical_text(parameters))); }

std::string warm_start_identity(const RunParameters& parameters, const std::string& source_run_id,
                                double source_max_strain) {
  std::string text = canonical_text(parameters);
  text.append("warm_start_from=").append(source_run_id).append(";");
  append(text, "source_max_strain", source_max_strain);
  return hex16(fnv1a(text));
}

}  // namespace granular::engine
