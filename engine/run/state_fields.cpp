#include "engine/run/state_fields.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>

namespace granular::engine::run {

void complete_columns(Record& record, const std::array<bool, kColumnCount>& present) {
  const std::size_t samples = record.recorded_strain.size();
  for (std::size_t k = 0; k < kColumnCount; ++k) {
    if (!present[k]) record.columns[k].assign(samples, std::numeric_limits<double>::quiet_NaN());
    if (record.columns[k].size() != samples)
      throw CheckpointError("checkpoint field 'record." + std::string(kSampleColumns[k].key) + "': " +
                            std::to_string(record.columns[k].size()) + " samples, the record has " +
                            std::to_string(samples));
  }
}

std::vector<double> sample_column(const std::vector<Sample>& series, double Sample::*member) {
  std::vector<double> column;
  column.reserve(series.size());
  for (const Sample& sample : series) column.push_back(sample.*member);
  return column;
}

void set_sample_column(std::vector<Sample>& series, double Sample::*member, const std::vector<double>& column,
                       std::string_view key) {
  if (column.size() != series.size())
    throw CheckpointError("checkpoint field '" + std::string(key) + "': " + std::to_string(column.size()) +
                          " samples, the series has " + std::to_string(series.size()));
  for (std::size_t k = 0; k < series.size(); ++k) series[k].*member = column[k];
}

const std::array<std::string_view, 21> kFormat9Parameters = {
    "S",           "I",           "mu_p",        "grains",          "height",           "polydispersity",
    "restitution", "kt_over_kn",  "seed",        "dt_fraction",     "bulk_margin",      "wall_mass_ratio",
    "overlap_limit", "transient_strain", "max_transient_strain", "min_strain", "max_strain", "rel_tol",
    "stopping_statistics", "sample_strain", "gamma_pdf"};

const std::array<std::string_view, 23> kFormat9Columns = {
    "mu",     "mu_top",     "mu_bot",   "mu_bulk",              "phi",    "I",       "Z",          "Z_nr",
    "zeta",   "dZ",         "dEk",      "Ep",                   "H",      "slip_bottom", "slip_top",
    "non_rattler_fraction", "Z_bulk",   "dZ_bulk", "Z_backbone", "dZ_backbone", "backbone_fraction",
    "I_lower", "I_upper"};

const std::array<std::string_view, 10> kFormat9SampleFields = {"strain", "mu", "mu_bulk", "phi", "Z",
                                                               "H",      "Ek", "Ep",      "I",   "V"};

void read_format9_parameters(checkpoint::Reader& r, RunParameters& parameters) {
  for (std::string_view name : kFormat9Parameters) {
    const schema::ParameterField* field = schema::find_parameter(name);
    if (field == nullptr) throw std::logic_error("format 9 names a parameter the table lacks: " + std::string(name));
    std::visit([&](auto* member) { r(*member); }, field->member(parameters));
  }
}

void read_format9_record_columns(checkpoint::Reader& r, Record& record) {
  std::array<bool, kColumnCount> present{};
  for (std::string_view key : kFormat9Columns) {
    const std::size_t index = column_index(key);
    if (index == kColumnCount) throw std::logic_error("format 9 names a column the table lacks: " + std::string(key));
    r(record.columns[index]);
    present[index] = true;
  }
  r(record.momentum);
  r(record.recorded_strain);
  complete_columns(record, present);
}

void read_format9_samples(checkpoint::Reader& r, std::vector<Sample>& series) {
  std::uint64_t samples = 0;
  r(samples);
  if (samples > r.remaining() / (sizeof(double) * kFormat9SampleFields.size()))
    throw CheckpointError("checkpoint: vector length beyond the blob");
  series.assign(samples, Sample{});
  for (Sample& sample : series) {
    for (std::string_view key : kFormat9SampleFields) {
      double* member = nullptr;
      for (const schema::SampleField& field : schema::sample_fields())
        if (field.key == key) member = &(sample.*field.member);
      if (member == nullptr) throw std::logic_error("format 9 names a sample field the table lacks: " + std::string(key));
      r(*member);
    }
  }
}

}  // namespace granular::engine::run
