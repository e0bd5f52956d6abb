// The service writes while HTTP readers read on their own connections: nobody waits, nobody
// sees "database is locked", readers see whole transactions only.
#include <atomic>
#include <thread>

#include "engine/identity.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Concurrency : public StoreTest {};

TEST_F(Concurrency, ReaderReadsWhileWriterWritesInALoop) {
  std::vector<engine::RunParameters> runs;
  for (int k = 0; k < 40; ++k) runs.push_back(point(100 + k, 0.01, 0.4));
  Store writer = Store::open(path_);
  const auto campaign = writer.create_campaign("busy", "{}", runs);

  std::atomic<bool> writing{true};
  std::atomic<int> reads{0};
  std::string reader_error;
  // Short busy timeout: a reader that had to wait for the writer would fail, not hang.
  StoreOptions impatient;
  impatient.busy_timeout = std::chrono::milliseconds(1);
  std::thread reader([&] {
    try {
      Store store = Store::open_read_only(path_, impatient);
      int last_finished = 0;
      while (writing.load() || reads.load() < 20) {
        const auto listed = store.find_campaign(campaign.id);
        const auto& p = listed->progress;
        // A snapshot: every run counted once, progress never goes back.
        if (p.total != 40 || p.pending + p.running + p.converged != 40)
          throw std::runtime_error("torn progress: " + std::to_string(p.pending) + "/" +
                                   std::to_string(p.running) + "/" + std::to_string(p.converged));
        if (p.converged < last_finished) throw std::runtime_error("progress went back");
        last_finished = p.converged;
        for (const auto& run : store.runs_of_campaign(campaign.id))
          if (run.state == RunState::converged && !run.statistics)
            throw std::runtime_error("a converged run without statistics");
        ++reads;
      }
    } catch (const std::exception& error) {
      reader_error = error.what();
    }
  });

  int finished = 0;
  while (auto claimed = writer.claim_next_run({"w", {}, {}})) {
    for (int k = 1; k <= 3; ++k)
      writer.save_checkpoint(claimed->lease, k, std::vector<std::byte>(4096, std::byte(k)));
    ASSERT_EQ(writer.finish_run(claimed->lease, testing::distinct_results(finished, 100)),
              WriteOutcome::stored);
    ++finished;
  }
  writing = false;
  reader.join();
  EXPECT_EQ(reader_error, "");
  EXPECT_EQ(finished, 40);
  EXPECT_GE(reads.load(), 20);
  EXPECT_EQ(writer.find_campaign(campaign.id)->progress.converged, 40);
}

TEST_F(Concurrency, SharedStoreSerialisesThreads) {
  SharedStore shared(Store::open(path_));
  std::vector<engine::RunParameters> runs;
  for (int k = 0; k < 40; ++k) runs.push_back(point(100, 0.001 * (k + 1), 0));
  shared.with([&](Store& store) { store.create_campaign("c", "{}", runs); });
  std::atomic<int> claims{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w)
    workers.emplace_back([&, w] {
      for (;;) {
        const auto claimed = shared.with([&](Store& store) {
          return store.claim_next_run({"local-" + std::to_string(w), {}, {}});
        });
        if (!claimed) return;
        ++claims;
        shared.with([&](Store& store) {
          return store.finish_run(claimed->lease, testing::distinct_results(1, 0));
        });
      }
    });
  for (auto& worker : workers) worker.join();
  EXPECT_EQ(claims.load(), 40);  // every run exactly once
  const auto progress = shared.with([](Store& store) { return store.list_campaigns()[0].progress; });
  EXPECT_EQ(progress.converged, 40);
}

}  // namespace
}  // namespace granular::store
