#pragma once
// Mapping between the engine's structs and table rows. Column lists are built from the fixed
// name tables below (never from values); every value goes through a bound parameter.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "engine/parameters.hpp"
#include "engine/results.hpp"
#include "store/sqlite.hpp"
#include "store/store.hpp"

namespace granular::store::codec {

// "a.run_id, a.engine_version, ..., a.lease_expires": the columns read_run expects.
std::string run_columns(std::string_view alias);
// Reads the columns of run_columns() starting at `first`; returns the next column index.
int read_run(const sqlite::Statement& row, int first, RunRecord& run);
// Reads the parameter columns alone (S ... gamma_pdf), starting at `first`.
engine::RunParameters read_parameters(const sqlite::Statement& row, int first);
// "S, I, mu_p, ..., gamma_pdf", the order read_parameters expects.
std::string parameter_columns(std::string_view alias);

void insert_run(sqlite::Database& database, const std::string& run_id,
                const engine::RunParameters& parameters, int priority, double cost, std::int64_t now);

// "a.run_id, a.status, ...": the columns read_statistics expects.
std::string statistics_columns(std::string_view alias);
// None if the row has no statistics (a LEFT JOIN without a match).
std::optional<engine::RunResults> read_statistics(const sqlite::Statement& row, int first);
void write_statistics(sqlite::Database& database, const std::string& run_id,
                      const engine::RunResults& results);

// Inserts samples[k] as index first_index + k when that index is a multiple of stride
// (existing indices are kept). Returns how many rows were inserted.
int insert_samples(sqlite::Database& database, const std::string& run_id,
                   std::uint64_t first_index, std::span<const engine::Sample> samples,
                   std::int64_t stride);
// Doubles the stride (dropping every other stored sample) until at most kMaxSeriesSamples are
// kept; returns the new stride.
std::int64_t decimate_series(sqlite::Database& database, const std::string& run_id,
                             std::int64_t stride);
std::vector<engine::Sample> read_series(sqlite::Database& database, const std::string& run_id);

void write_gamma_pdf(sqlite::Database& database, const std::string& run_id,
                     const engine::GammaHistogram& histogram);
engine::GammaHistogram read_gamma_pdf(sqlite::Database& database, const std::string& run_id);

}  // namespace granular::store::codec
