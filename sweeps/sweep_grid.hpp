#pragma once
// The grid of a sweep file: its axes, which are the parameter table's point fields
// (engine/schema/parameter_fields.hpp: key, member, range, default), and the runs that "grid"
// and "points" give, each value with the JSON path it came from. A part of the parser
// (sweep_file.cpp); nothing else needs it.
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/schema/parameter_fields.hpp"

namespace granular::sweeps::detail {

// Where a value came from: its JSON path and, if the user wrote it there, its text.
struct Source {
  std::string path, text;
};
using Sources = std::map<std::string, Source>;  // ParameterError field -> source

// A run with, for each ParameterError field, where its value came from.
struct SourcedRun {
  engine::RunParameters parameters;
  Sources sources;  // "S" -> {"/grid/S/1", "-5"}, ...
};

// The grid's axes are the parameter table's point fields, in its order: the keys of "grid", of a
// point and of an override's "where", and the order a grid expands in (the first outermost).
const std::vector<const engine::schema::ParameterField*>& axis_fields();
const std::vector<std::string>& axis_keys();
// The axes' keys for a message, in the table's order: joined by ", ", with `last` before the
// last one (" and ": "S, I and ..."), each in quotes when `quoted`.
std::string axis_list(const std::string& last = ", ", bool quoted = false);
// A run's value on one axis, to set it (every axis is a real number).
double& axis_member(const engine::schema::ParameterField& axis, engine::RunParameters& run);

// The runs of "grid": every combination of its axes' values, the last axis fastest (S outer,
// the last axis inner); an axis left out stays at the engine's default state point.
std::vector<SourcedRun> expand_grid(const nlohmann::json& grid, const SourcedRun& base);
// The runs of "points", appended to `runs`: each point gives every axis. Returns the canonical
// points (the values as numbers).
nlohmann::json read_points(const nlohmann::json& points, const SourcedRun& base,
                           std::vector<SourcedRun>& runs);

}  // namespace granular::sweeps::detail
