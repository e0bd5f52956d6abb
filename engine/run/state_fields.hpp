#pragma once
// The checkpoint's field lists of a run (engine/checkpoint/archive.hpp): the state of a
// Simulation and a prepared packing, each once keyed (format 10, written and read) and once in
// format 9's positions (read only, so that the end states stored before format 10 still extend
// and warm start). Every field that can influence a later step is listed; a field missing here
// breaks bit-identical restore (tests/engine/checkpoint_test.cpp).
//
// Keyed names: the run parameters under "parameters.<name>" (a packing's under "made_for.<name>",
// engine/schema/parameter_fields.cpp), the record's columns under "record.<key>"
// (engine/run/sample_columns.hpp), the time series column by column under "series.<key>"
// (engine/schema/statistic_fields.cpp's sample_fields), every other field under its own name.
// A field the blob lacks keeps its default (archive.hpp): a parameter its RunParameters default,
// a record column NaN over the record's length, a time-series field its Sample default.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/checkpoint/archive.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/results.hpp"
#include "engine/run/preparation.hpp"
#include "engine/run/record.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/statistic_fields.hpp"

namespace granular::engine::run {

// ---- format 10: keyed ------------------------------------------------------------------------
template <class A>
void keyed_parameters(A& a, std::string_view prefix, RunParameters& parameters) {
  for (const schema::ParameterField& field : schema::parameter_fields())
    std::visit([&](auto* member) { a(std::string(prefix).append(field.name), *member); }, field.member(parameters));
}

// After reading: a column the blob lacked NaN over the record's length; a column of another
// length refused (CheckpointError naming it).
void complete_columns(Record& record, const std::array<bool, kColumnCount>& present);

template <class A>
void keyed_record_columns(A& a, Record& record) {
  std::array<bool, kColumnCount> present{};
  for (std::size_t k = 0; k < kColumnCount; ++k)
    present[k] = a(std::string("record.").append(kSampleColumns[k].key), record.columns[k]);
  a("record.momentum", record.momentum);
  a("record.recorded_strain", record.recorded_strain);
  if constexpr (A::reading) complete_columns(record, present);
}

// The time series column by column, so that a sample field added later reads as its default.
std::vector<double> sample_column(const std::vector<Sample>& series, double Sample::*member);
void set_sample_column(std::vector<Sample>& series, double Sample::*member, const std::vector<double>& column,
                       std::string_view key);

template <class A>
void keyed_samples(A& a, std::vector<Sample>& series) {
  std::uint64_t samples = series.size();
  a("series.samples", samples);
  if constexpr (A::reading) series.assign(samples, Sample{});
  for (const schema::SampleField& field : schema::sample_fields()) {
    std::vector<double> column = A::reading ? std::vector<double>{} : sample_column(series, field.member);
    const std::string name = std::string("series.").append(field.key);
    if (a(name, column) && A::reading) set_sample_column(series, field.member, column, name);
  }
}

// The state of a Simulation (its State struct, S here).
template <class A, class S>
void keyed_state_fields(A& a, S& s) {
  keyed_parameters(a, "parameters.", s.parameters);
  a("system", s.system); a("random", s.random); a("built_height", s.built_height);
  a("top.feedback", s.system.top.feedback);
  a("phase", s.phase); a("status", s.status); a("message", s.message);
  a("steps", s.steps); a("preparation_steps", s.preparation_steps); a("shear_steps", s.shear_steps);
  a("strain", s.strain); a("samples_taken", s.samples_taken);
  a("record.measuring_start_strain", s.record.measuring_start_strain);
  a("record.steady_first", s.record.steady_first);
  a("record.next_truncation_at", s.record.next_truncation_at);
  a("record.steady_note", s.record.steady_note);
  a("record.record_start_strain", s.record.record_start_strain);
  a("rate.brake_note", s.rate.brake_note); a("rate.correction", s.rate.correction);
  a("rate.transient_H", s.rate.transient_H);
  a("stopping.last_unconverged", s.stopping.last_unconverged);
  a("stopping.steady_reason", s.stopping.steady_reason);
  a("record.overlaps", s.record.overlaps); a("transient_overlaps", s.transient_overlaps);
  a("wall_sums", s.wall_sums); a("ledger", s.ledger);
  keyed_record_columns(a, s.record);
  a("record.mean_profile", s.record.mean_profile);
  keyed_samples(a, s.series);
  a("record.gamma", s.record.gamma);
  a("prepared", s.prepared);
  a("record.gamma_kappa1p5", s.record.gamma_kappa1p5);
  a("record.gamma_kappa2", s.record.gamma_kappa2);
  a("record.gamma_mean_rate", s.record.gamma_mean_rate);
  // Only with gamma_displacement (read above with the parameters), so that a state without it is
  // written as before, bit for bit.
  if (s.parameters.measure.gamma_displacement) {
    a("bodies.x_travel", s.system.bodies.x_travel);
    a("record.gamma_displacement", s.record.gamma_displacement);
    a("record.gamma_displacement_mean_rate", s.record.gamma_displacement_mean_rate);
    a("record.travel_start_time", s.record.travel_start_time);
  }
}

template <class A>
void keyed_packing_fields(A& a, PreparedPacking& packing) {
  keyed_parameters(a, "made_for.", packing.made_for);
  a("system", packing.system);
  a("built_height", packing.built_height);
  a("preparation_steps", packing.preparation_steps);
}

// ---- format 9: positional, as the engine wrote it up to 7576f95 -------------------------------
// Its parameters, record columns and sample fields, in its order (a parameter renamed later
// keeps its format-9 place here under the new name).
extern const std::array<std::string_view, 21> kFormat9Parameters;
extern const std::array<std::string_view, 23> kFormat9Columns;
extern const std::array<std::string_view, 10> kFormat9SampleFields;

void read_format9_parameters(checkpoint::Reader& r, RunParameters& parameters);
void read_format9_record_columns(checkpoint::Reader& r, Record& record);
void read_format9_samples(checkpoint::Reader& r, std::vector<Sample>& series);

template <class S>
void read_format9_state(checkpoint::Reader& r, S& s) {
  read_format9_parameters(r, s.parameters);
  r(s.system); r(s.random); r(s.built_height);
  r(s.phase); r(s.status); r(s.message); r(s.steps); r(s.preparation_steps); r(s.shear_steps);
  r(s.strain); r(s.samples_taken);
  r(s.record.measuring_start_strain); r(s.record.steady_first); r(s.record.next_truncation_at);
  r(s.record.steady_note);
  r(s.rate.brake_note); r(s.record.record_start_strain); r(s.stopping.last_unconverged);
  r(s.stopping.steady_reason);
  r(s.rate.correction);
  r(s.record.overlaps); r(s.transient_overlaps); r(s.rate.transient_H);
  r(s.wall_sums); r(s.ledger);
  read_format9_record_columns(r, s.record);
  r(s.record.mean_profile);
  read_format9_samples(r, s.series);
  r(s.record.gamma); r(s.prepared);
  // The packing the state keeps is itself a blob of format 9: kept in this engine's format, so
  // that the state reads and writes as one written by this engine.
  if (!s.prepared.empty()) s.prepared = packing_blob(read_packing(s.prepared));
}

// ---- either format ---------------------------------------------------------------------------
template <class S>
void read_state(std::span<const std::byte> blob, S& s) {
  checkpoint::Reader body(blob, checkpoint::Kind::full_state);
  if (body.version() == checkpoint::kPositionalFormatVersion) {
    read_format9_state(body, s);
    body.expect_end();
    return;
  }
  checkpoint::KeyedReader keyed(body);
  keyed_state_fields(keyed, s);
  keyed.expect_every_entry_read();
}

template <class S>
std::vector<std::byte> write_state(S& s) {
  checkpoint::KeyedWriter w;
  keyed_state_fields(w, s);
  return w.finish(checkpoint::Kind::full_state);
}

}  // namespace granular::engine::run
