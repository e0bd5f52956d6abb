// Writes the checkpoint fixture of tests/engine/checkpoint_format_test.cpp: the small run of
// tests/engine/run_fixture.hpp stopped mid-record (kFixtureStepsIntoRecord steps after the
// record began): its checkpoint, its prepared packing, and the state at the end of the same run
// (what the engine that wrote them gives uninterrupted), into the three files named on the
// command line.
//
// The committed tests/engine/data/{checkpoint,packing,final}_format9.bin were written by the
// engine of commit 7576f95 (checkpoint format 9, the last positional one). To write them again
// (they come out the same, byte for byte):
//   git worktree add /tmp/format9 7576f95
//   cp tests/engine/tools/write_checkpoint_fixture.cpp /tmp/format9/
//   cd /tmp/format9 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF && cmake --build build --target granular_engine
//   g++ -std=c++20 -O2 -I. write_checkpoint_fixture.cpp build/engine/libgranular_engine.a -o write_fixture
//   ./write_fixture checkpoint_format9.bin packing_format9.bin final_format9.bin
// Built in this tree (target write_checkpoint_fixture) it writes the current format.
#include <cstdio>
#include <span>
#include <vector>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace {
constexpr std::uint64_t kFixtureStepsIntoRecord = 123;

bool write(const char* path, std::span<const std::byte> blob) {
  std::FILE* out = std::fopen(path, "wb");
  if (out && std::fwrite(blob.data(), 1, blob.size(), out) == blob.size() && std::fclose(out) == 0) return true;
  std::perror(path);
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace granular::engine;
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s STATE_OUTPUT PACKING_OUTPUT FINAL_STATE_OUTPUT\n", argv[0]);
    return 2;
  }
  Simulation simulation(granular::engine::testing::small_run());
  while (simulation.progress().phase != Phase::measuring) simulation.advance(1);
  simulation.advance(kFixtureStepsIntoRecord);
  const std::vector<std::byte> blob = simulation.checkpoint();
  if (!write(argv[1], blob) || !write(argv[2], simulation.prepared_packing())) return 1;
  std::printf("%zu bytes at step %llu (%s, mu %g)\n", blob.size(),
              static_cast<unsigned long long>(simulation.progress().steps), to_string(simulation.progress().phase),
              simulation.progress().mu);
  while (!simulation.done()) simulation.advance(1000);
  return write(argv[3], simulation.checkpoint()) ? 0 : 1;
}
