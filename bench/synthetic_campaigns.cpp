// Fills a store with synthetic campaigns (bench/synthetic_campaigns.hpp) for the read-path
// benchmark: bench/http_load.sh and the campaign-page timing.
//
//   synthetic_campaigns DB [S_COUNT I_COUNT MU_P_COUNT NAME]...
//   synthetic_campaigns /tmp/big.db 6 20 6 synthetic-720 10 100 10 synthetic-10000  (the default)
#include "bench/synthetic_campaigns.hpp"

#include <chrono>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  using granular::bench::Grid;
  const char* usage =
      "usage: synthetic_campaigns DB [S_COUNT I_COUNT MU_P_COUNT NAME]...\n"
      "Fills the store DB with synthetic campaigns written through the store's API (default: a 720-run\n"
      "and a 10 000-run campaign), for bench/http_load.sh and the campaign-page timing.\n";
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::printf("%s", usage);
    return 0;
  }
  // A DB path that starts with '-' is a mistyped option, not a file to create.
  if (argc < 2 || (argc - 2) % 4 != 0 || argv[1][0] == '-') {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  std::vector<Grid> grids;
  for (int k = 2; k + 3 < argc; k += 4) grids.push_back({std::stoi(argv[k]), std::stoi(argv[k + 1]), std::stoi(argv[k + 2]), argv[k + 3]});
  if (grids.empty()) grids = {{6, 20, 6, "synthetic-720"}, {10, 100, 10, "synthetic-10000"}};
  auto store = granular::store::Store::open(argv[1]);
  std::mt19937_64 random(20171);
  for (const Grid& grid : grids) {
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t id = granular::bench::fill_synthetic_campaign(store, grid, random);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("campaign %lld %s: %d runs in %.1f s\n", static_cast<long long>(id), grid.name.c_str(),
                store.find_campaign(id)->progress.total, seconds);
  }
  return 0;
}
