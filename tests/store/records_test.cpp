// Packing cache, provenance and Slurm jobs.
#include "engine/identity.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Records : public StoreTest {};

TEST_F(Records, PackingIsSharedByRunsThatDifferOnlyInShear) {
  Store store = open();
  const auto slow = point(1000, 0.001, 0.4, 20), fast = point(1000, 0.1, 0.4, 50);
  const std::vector<std::byte> packing(2048, std::byte{0x42});
  EXPECT_FALSE(store.load_packing(packing_key(slow)));
  EXPECT_TRUE(store.save_packing(packing_key(slow), packing));
  EXPECT_EQ(store.load_packing(packing_key(fast)), packing);  // I and max_strain do not matter
  EXPECT_FALSE(store.save_packing(packing_key(fast), std::vector<std::byte>(1)));  // first kept
  EXPECT_EQ(store.load_packing(packing_key(fast)), packing);
  auto other_seed = slow, frictionless = slow, elastic = slow, finer_dt = slow, heavier_wall = slow;
  other_seed.system.seed = 2;
  frictionless.point.friction = 0.0;
  elastic.system.restitution = 0.9;
  // Preparation integrates with dt and the wall mass: both key the packing apart (issue 10).
  finer_dt.system.dt_fraction = 0.01;
  heavier_wall.system.wall_mass_ratio = 2.0;
  for (const auto& other : {other_seed, frictionless, elastic, finer_dt, heavier_wall})
    EXPECT_FALSE(store.load_packing(packing_key(other)));
  auto wider_bulk = slow;  // the bulk margin is a measurement choice: the packing is shared
  wider_bulk.system.bulk_margin = 3;
  EXPECT_EQ(store.load_packing(packing_key(wider_bulk)), packing);
}

TEST_F(Records, PackingIsKeptApartForEveryParameterThePreparationReads) {
  Store store = open();
  const auto base = point(1000, 0.01, 0.4);
  store.save_packing(packing_key(base), std::vector<std::byte>(8, std::byte{1}));
  auto finer_dt = base, heavier_wall = base, stiffer_tangent = base, wider = base;
  finer_dt.system.dt_fraction = 0.01;       // dt of the preparation
  heavier_wall.system.wall_mass_ratio = 2;  // the wall's fall
  stiffer_tangent.system.kt_over_kn = 0.25;
  wider.system.polydispersity = 0.1;
  for (const auto& other : {finer_dt, heavier_wall, stiffer_tangent, wider})
    EXPECT_FALSE(store.load_packing(packing_key(other))) << engine::run_identity(other);
  auto other_margin = base;
  other_margin.system.bulk_margin = 3;  // a measurement, not the preparation
  EXPECT_TRUE(store.load_packing(packing_key(other_margin)));
}

TEST_F(Records, ProvenanceIsKeptInOrder) {
  Store store = open();
  const auto parameters = point(100, 0.01, 0);
  store.create_campaign("c", "{}", std::vector{parameters});
  const auto run_id = engine::run_identity(parameters);
  const auto here = local_provenance(1, "started from packing 7");
  EXPECT_FALSE(here.code_version.empty());
  EXPECT_FALSE(here.host.empty());
  store.add_provenance(run_id, here);
  advance_clock(5000);
  store.add_provenance(run_id, {"v2", "gcc -O2", "node7", 1, "resumed at strain 12.5", 0});
  const auto records = store.provenance_of(run_id);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].note, "started from packing 7");
  EXPECT_EQ(records[0].code_version, here.code_version);
  EXPECT_EQ(records[0].compiler_flags, here.compiler_flags);
  EXPECT_EQ(records[1].host, "node7");
  EXPECT_EQ(records[1].recorded_ms - records[0].recorded_ms, 5000);
  EXPECT_THROW(store.add_provenance("0000000000000000", here), NotFoundError);
}

TEST_F(Records, SlurmJobsAreUpdatedByOnePoll) {
  Store store = open();
  store.record_slurm_job({"101", 2, "submitted", "partition debug, 01:00:00", 0, 0});
  advance_clock(1000);
  store.record_slurm_job({"102", 4, "submitted", "", 0, 0});
  const std::vector<std::pair<std::string, std::string>> poll = {
      {"101", "running"}, {"102", "pending"}, {"999", "running"}};
  advance_clock(1000);
  store.update_slurm_job_states(poll);
  const auto jobs = store.list_slurm_jobs();
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].job_id, "102");  // newest first
  EXPECT_EQ(jobs[0].state, "pending");
  EXPECT_EQ(jobs[1].state, "running");
  EXPECT_EQ(jobs[1].workers, 2);
  EXPECT_EQ(jobs[1].updated_ms - jobs[1].submitted_ms, 2000);
}

TEST_F(Records, TimesFormatAsUtc) {
  EXPECT_EQ(iso8601_utc(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(iso8601_utc(1'800'000'000'250), "2027-01-15T08:00:00.250Z");
}

}  // namespace
}  // namespace granular::store
