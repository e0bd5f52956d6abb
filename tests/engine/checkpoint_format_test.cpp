// Keyed checkpoints (format 10) and the positional format 9 they replaced: a run checkpointed
// by the engine before the change (tests/engine/data/*_format9.bin, written by commit 7576f95
// with tests/engine/tools/write_checkpoint_fixture.cpp, which says how to write them again)
// resumes and ends bit-identical to an uninterrupted run of this engine; a format-10 blob that
// lacks a field takes its default; a field the reader does not know is refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "engine/checkpoint/archive.hpp"
#include "engine/run/preparation.hpp"
#include "engine/run/state_fields.hpp"
#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::expect_identical;
using testing::run_to_end;
using testing::small_run;

std::vector<std::byte> fixture(const std::string& name) {
  std::ifstream in(std::string(GRANULAR_SOURCE_DIR) + "/tests/engine/data/" + name, std::ios::binary);
  EXPECT_TRUE(in) << name;
  const std::vector<char> chars{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::byte> bytes(chars.size());
  for (std::size_t k = 0; k < chars.size(); ++k) bytes[k] = static_cast<std::byte>(chars[k]);
  return bytes;
}

std::uint32_t format_of(const std::vector<std::byte>& blob) {
  std::uint32_t version = 0;
  std::memcpy(&version, blob.data() + 8, sizeof version);
  return version;
}

// The entries of a format-10 blob, to take one out or put one in.
struct Entry {
  std::string name;
  std::vector<std::byte> bytes;
};
std::vector<Entry> entries_of(const std::vector<std::byte>& blob, checkpoint::Kind kind) {
  checkpoint::Reader body(blob, kind);
  std::vector<Entry> entries;
  while (!body.at_end()) {
    Entry entry;
    body(entry.name);
    body(entry.bytes);
    entries.push_back(std::move(entry));
  }
  return entries;
}
std::vector<std::byte> blob_of(const std::vector<Entry>& entries, checkpoint::Kind kind) {
  checkpoint::Writer w;
  for (const Entry& entry : entries) {
    w(entry.name);
    w(entry.bytes);
  }
  return w.finish(kind);
}
std::vector<std::byte> without(const std::vector<std::byte>& blob, const std::string& name,
                               checkpoint::Kind kind = checkpoint::Kind::full_state) {
  std::vector<Entry> entries = entries_of(blob, kind);
  const auto before = entries.size();
  std::erase_if(entries, [&name](const Entry& entry) { return entry.name == name; });
  EXPECT_EQ(entries.size() + 1, before) << name;
  return blob_of(entries, kind);
}

// The fixtures hold the bits of a Release build for x86-64-v3 (FMA changes the last bits:
// engine/CMakeLists.txt). Another build reads and resumes them, but ends in bits of its own.
bool same_code_generation_as_the_fixtures() {
#ifdef GRANULAR_ENGINE_MARCH
  return std::string_view(GRANULAR_ENGINE_MARCH) == "x86-64-v3";
#else
  return false;
#endif
}

// A column added after format 9 (zeta_fraction): a format-9 state has it NaN over its record.
bool in_format9(std::string_view column) {
  return std::find(run::kFormat9Columns.begin(), run::kFormat9Columns.end(), column) != run::kFormat9Columns.end();
}

// State fields and statistics added after format 9 that are not record columns: Γ̇ with the
// wider coarse-graining widths (a format-9 state resumes with them empty).
constexpr std::array<std::string_view, 3> kNewerStateFields = {"record.gamma_kappa1p5", "record.gamma_kappa2",
                                                               "record.gamma_mean_rate"};
constexpr std::array<std::string_view, 3> kNewerStatistics = {"dGamma_kappa1p5", "dGamma_kappa2",
                                                              "dGamma_mean_rate"};
bool newer_statistic(const schema::StatisticField& field) {
  if (std::find(kNewerStatistics.begin(), kNewerStatistics.end(), field.key) !=
      kNewerStatistics.end())
    return true;
  return !field.series.empty() && !in_format9(field.series);
}

// Every number of two results bit for bit, but the statistics of the columns format 9 lacks.
void expect_identical_but_newer_columns(const RunResults& a, const RunResults& b) {
  RunResults a_old = a, b_old = b;
  for (const auto& field : schema::statistic_fields()) {
    if (!newer_statistic(field)) continue;
    if (field.estimate) {
      a_old.*field.estimate = b_old.*field.estimate = Estimate{};
    } else {
      a_old.*field.scalar = b_old.*field.scalar = 0;
    }
  }
  expect_identical(a_old, b_old);
}

// Every entry of two format-10 states bit for bit, but the columns format 9 lacks.
void expect_same_state_but_newer_columns(const std::vector<std::byte>& a, const std::vector<std::byte>& b) {
  const std::vector<Entry> x = entries_of(a, checkpoint::Kind::full_state), y = entries_of(b, checkpoint::Kind::full_state);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_EQ(x[k].name, y[k].name);
    const bool newer = (x[k].name.starts_with("record.") &&
                        run::column_index(x[k].name.substr(7)) < run::kColumnCount &&
                        !in_format9(x[k].name.substr(7))) ||
                       std::find(kNewerStateFields.begin(), kNewerStateFields.end(), x[k].name) !=
                           kNewerStateFields.end();
    if (!newer) {
      EXPECT_EQ(x[k].bytes, y[k].bytes) << x[k].name;
    }
  }
}

// The small run, checkpointed a few samples into its record.
std::vector<std::byte> mid_record_checkpoint() {
  Simulation simulation(small_run());
  while (simulation.progress().phase != Phase::measuring) simulation.advance(1);
  simulation.advance(123);
  return simulation.checkpoint();
}

TEST(CheckpointFormat, AFormat9CheckpointOfThePreviousEngineResumesBitIdenticalToAnUninterruptedRun) {
  const std::vector<std::byte> old_blob = fixture("checkpoint_format9.bin");
  ASSERT_EQ(format_of(old_blob), checkpoint::kPositionalFormatVersion);
  Simulation resumed = Simulation::restore(old_blob);
  EXPECT_EQ(resumed.progress().phase, Phase::measuring);
  if (!same_code_generation_as_the_fixtures()) {
    Simulation again = Simulation::restore(resumed.checkpoint());
    run_to_end(resumed);
    run_to_end(again);
    expect_identical(resumed.results(), again.results());
    GTEST_SKIP() << "not the fixtures' code generation: resumed, not compared with their bits";
  }
  Simulation uninterrupted(resumed.parameters());
  run_to_end(resumed);
  run_to_end(uninterrupted);
  expect_identical_but_newer_columns(resumed.results(), uninterrupted.results());
  // Every field of the state, the record's series among them.
  expect_same_state_but_newer_columns(resumed.checkpoint(), uninterrupted.checkpoint());
  EXPECT_EQ(format_of(resumed.checkpoint()), checkpoint::kFormatVersion);
  // A column added since (zeta_fraction) is measured from the resumption on; the wider Γ̇
  // kernels, not asked for by the old parameters (gamma_wide_kernels takes its default), not.
  EXPECT_TRUE(std::isfinite(resumed.results().zeta_fraction.mean));
  EXPECT_TRUE(std::isnan(resumed.results().dGamma_kappa2));
  EXPECT_TRUE(std::isnan(resumed.results().dGamma_mean_rate));
}

TEST(CheckpointFormat, ThePreviousEnginesFinalStateIsThisEnginesUninterruptedRunBitForBit) {
  // Written by the engine of format 9 at the end of the same run: its state, read here, is what
  // this engine's uninterrupted run ends in, and its results are the same bits.
  Simulation old_end = Simulation::restore(fixture("final_format9.bin"));
  ASSERT_TRUE(old_end.done());
  if (!same_code_generation_as_the_fixtures()) GTEST_SKIP() << "not the fixtures' code generation";
  Simulation uninterrupted(old_end.parameters());
  run_to_end(uninterrupted);
  expect_identical_but_newer_columns(old_end.results(), uninterrupted.results());
  expect_same_state_but_newer_columns(old_end.checkpoint(), uninterrupted.checkpoint());
  // A column added since has no sample in the old record.
  EXPECT_TRUE(std::isnan(old_end.results().zeta_fraction.mean));
  EXPECT_TRUE(std::isnan(old_end.results().dGamma_kappa2));
}

TEST(CheckpointFormat, AFormat9PackingStartsTheRunItWasMadeFor) {
  const std::vector<std::byte> packing = fixture("packing_format9.bin");
  ASSERT_EQ(format_of(packing), checkpoint::kPositionalFormatVersion);
  Simulation reused(small_run(), packing), fresh(small_run());
  run_to_end(reused);
  run_to_end(fresh);
  EXPECT_EQ(reused.results().preparation_steps, run::read_packing(packing).preparation_steps);
  // Written again it is keyed.
  EXPECT_EQ(format_of(fresh.prepared_packing()), checkpoint::kFormatVersion);
  if (!same_code_generation_as_the_fixtures()) GTEST_SKIP() << "not the fixtures' code generation";
  // The same packing as this engine prepares, and the same run from it.
  expect_identical(reused.results(), fresh.results());
  EXPECT_EQ(run::packing_blob(run::read_packing(packing)), fresh.prepared_packing());
}

TEST(CheckpointFormat, AKeyedCheckpointRestoresToTheSameBytesAndNamesEveryField) {
  const std::vector<std::byte> blob = mid_record_checkpoint();
  ASSERT_EQ(format_of(blob), checkpoint::kFormatVersion);
  EXPECT_EQ(Simulation::restore(blob).checkpoint(), blob);
  std::vector<std::string> names;
  for (const Entry& entry : entries_of(blob, checkpoint::Kind::full_state)) names.push_back(entry.name);
  for (const char* name : {"parameters.mu_p", "system", "record.mu", "record.Z_nr", "record.momentum", "series.V",
                           "prepared"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
}

TEST(CheckpointFormat, ASeriesTheBlobLacksIsNaNOverTheRecordAndLeftOutByItsFiniteReducer) {
  const std::vector<std::byte> blob = mid_record_checkpoint();
  // Z_nr is averaged over its finite samples, and no other statistic reads it.
  Simulation resumed = Simulation::restore(without(blob, "record.Z_nr"));
  Simulation uninterrupted = Simulation::restore(blob);
  run_to_end(resumed);
  run_to_end(uninterrupted);
  const RunResults a = resumed.results(), b = uninterrupted.results();
  EXPECT_TRUE(std::isfinite(a.Z_nr.mean));
  for (const auto& field : schema::statistic_fields()) {
    if (field.key == "Z_nr") continue;
    if (field.estimate) {
      EXPECT_TRUE(testing::same_bits((a.*field.estimate).mean, (b.*field.estimate).mean)) << field.key;
    } else {
      EXPECT_TRUE(testing::same_bits(a.*field.scalar, b.*field.scalar)) << field.key;
    }
  }
}

TEST(CheckpointFormat, AParameterOrFieldTheBlobLacksTakesItsDefault) {
  const std::vector<std::byte> blob = mid_record_checkpoint();
  ASSERT_NE(small_run().convergence.min_strain, RunParameters{}.convergence.min_strain);
  const Simulation restored = Simulation::restore(without(blob, "parameters.min_strain"));
  EXPECT_EQ(restored.parameters().convergence.min_strain, RunParameters{}.convergence.min_strain);
  EXPECT_EQ(restored.parameters().point.friction, small_run().point.friction);

  RunParameters parameters = small_run();
  Simulation simulation(parameters);
  run_to_end(simulation);
  const std::vector<std::byte> packing = without(simulation.prepared_packing(), "made_for.restitution",
                                                 checkpoint::Kind::prepared_packing);
  EXPECT_EQ(run::read_packing(packing).made_for.system.restitution, RunParameters{}.system.restitution);
}

TEST(CheckpointFormat, AFieldTheReaderDoesNotKnowOrOfAnotherSizeIsRefusedByName) {
  const std::vector<std::byte> blob = mid_record_checkpoint();
  std::vector<Entry> entries = entries_of(blob, checkpoint::Kind::full_state);
  entries.push_back({"record.no_such_series", {}});
  try {
    Simulation::restore(blob_of(entries, checkpoint::Kind::full_state));
    ADD_FAILURE() << "an unknown field was accepted";
  } catch (const CheckpointError& error) {
    EXPECT_NE(std::string(error.what()).find("record.no_such_series"), std::string::npos) << error.what();
  }
  entries.pop_back();
  for (Entry& entry : entries)
    if (entry.name == "strain") entry.bytes.resize(4);
  try {
    Simulation::restore(blob_of(entries, checkpoint::Kind::full_state));
    ADD_FAILURE() << "a short field was accepted";
  } catch (const CheckpointError& error) {
    EXPECT_NE(std::string(error.what()).find("'strain'"), std::string::npos) << error.what();
  }
  // A column of another length than the record.
  entries = entries_of(blob, checkpoint::Kind::full_state);
  checkpoint::Writer short_column;
  short_column(std::vector<double>{1.0});
  for (Entry& entry : entries)
    if (entry.name == "record.mu_bulk") entry.bytes = short_column.bytes();
  EXPECT_THROW(Simulation::restore(blob_of(entries, checkpoint::Kind::full_state)), CheckpointError);
}

}  // namespace
}  // namespace granular::engine
