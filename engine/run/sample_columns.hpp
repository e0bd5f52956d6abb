#pragma once
// The record's sample columns: one row per recorded series, its key and how it is taken from a
// sample (SampleMeasures). The key is the statistic's key in engine/schema/statistic_fields.cpp,
// whose row says how the column is reduced over the steady part, and the series' name in a
// checkpoint. Record::append, the checkpoint and steady_statistics walk this table, so a new
// series is one row here (appended anywhere: nothing depends on the order but the checkpoint's
// format 9, which names its own columns).
#include <array>
#include <cstddef>
#include <string_view>

#include "engine/run/sampler.hpp"

namespace granular::engine::run {

struct SampleColumn {
  std::string_view key;
  double (*take)(const SampleMeasures& sample);
};

// A count a sample does not have (Z_nr without a backbone, the bulk backbone's counts when it
// dissolved) is NaN there, and its finite-only reducer leaves it out.
inline constexpr std::array kSampleColumns = {
    // μ of the walls' forces, of each wall, and of the bulk's stress
    SampleColumn{"mu", [](const SampleMeasures& s) { return s.mu; }},
    SampleColumn{"mu_top", [](const SampleMeasures& s) { return s.mu_top; }},
    SampleColumn{"mu_bot", [](const SampleMeasures& s) { return s.mu_bot; }},
    SampleColumn{"mu_bulk", [](const SampleMeasures& s) { return s.mu_bulk; }},
    // the flow: φ and the bulk's measured I
    SampleColumn{"phi", [](const SampleMeasures& s) { return s.phi; }},
    SampleColumn{"I", [](const SampleMeasures& s) { return s.I; }},
    // the contacts of all free grains
    SampleColumn{"Z", [](const SampleMeasures& s) { return s.counts.Z; }},
    SampleColumn{"Z_nr", [](const SampleMeasures& s) { return s.counts.Z_nr; }},
    SampleColumn{"zeta", [](const SampleMeasures& s) { return s.counts.zeta; }},
    SampleColumn{"dZ", [](const SampleMeasures& s) { return s.dZ; }},
    // δE_k, E_p, the gap, the walls' slips
    SampleColumn{"dEk", [](const SampleMeasures& s) { return s.dEk; }},
    SampleColumn{"Ep", [](const SampleMeasures& s) { return s.Ep; }},
    SampleColumn{"H", [](const SampleMeasures& s) { return s.H; }},
    SampleColumn{"slip_bottom", [](const SampleMeasures& s) { return s.slip.bottom; }},
    SampleColumn{"slip_top", [](const SampleMeasures& s) { return s.slip.top; }},
    SampleColumn{"non_rattler_fraction", [](const SampleMeasures& s) { return s.counts.non_rattler_fraction; }},
    // Maxwell counts on the bulk grains, rattlers in and out
    SampleColumn{"Z_bulk", [](const SampleMeasures& s) { return s.bulk.Z; }},
    SampleColumn{"dZ_bulk", [](const SampleMeasures& s) { return s.bulk.dZ; }},
    SampleColumn{"Z_backbone", [](const SampleMeasures& s) { return s.backbone.Z; }},
    SampleColumn{"dZ_backbone", [](const SampleMeasures& s) { return s.backbone.dZ; }},
    SampleColumn{"backbone_fraction", [](const SampleMeasures& s) { return s.backbone.fraction; }},
    // measured I in the lower and upper halves of the bulk
    SampleColumn{"I_lower", [](const SampleMeasures& s) { return s.I_lower; }},
    SampleColumn{"I_upper", [](const SampleMeasures& s) { return s.I_upper; }},
    SampleColumn{"zeta_fraction", [](const SampleMeasures& s) { return s.counts.zeta_fraction; }},
    // the seed's readings beside ours (docs/results/definitions.md)
    SampleColumn{"dZ_zeta_fraction", [](const SampleMeasures& s) { return s.dZ_zeta_fraction; }},
    SampleColumn{"dZ_bulk_zeta_fraction", [](const SampleMeasures& s) { return s.bulk.dZ_zeta_fraction; }},
    SampleColumn{"dEp_grains", [](const SampleMeasures& s) { return s.dEp_grains; }},
    SampleColumn{"phi_cell", [](const SampleMeasures& s) { return s.phi_cell; }},
    SampleColumn{"phi_overlap_corrected", [](const SampleMeasures& s) { return s.phi_overlap_corrected; }},
    // each grain's rotational part of δE_k (NaN unless MeasureParameters::rotational_energy)
    SampleColumn{"dEk_rot", [](const SampleMeasures& s) { return s.dEk_rot; }},
};
inline constexpr std::size_t kColumnCount = kSampleColumns.size();

// The column's index in kSampleColumns (kColumnCount if there is none).
constexpr std::size_t column_index(std::string_view key) {
  for (std::size_t k = 0; k < kSampleColumns.size(); ++k)
    if (kSampleColumns[k].key == key) return k;
  return kColumnCount;
}

// A column named in the code (record["mu"]): a key not in the table does not compile.
struct ColumnKey {
  std::size_t index;
  consteval ColumnKey(const char* key) : index(column_index(key)) {  // NOLINT: implicit from a literal on purpose
    if (index == kColumnCount) throw "not a sample column";
  }
};

}  // namespace granular::engine::run
