#pragma once
// A whole campaign through the real binary, as a user runs one: the sweep written to a fresh
// folder, `granular run --jobs 2` into a new store, then `granular export --format json`.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include "tests/e2e/process.hpp"

namespace e2e_campaign {

struct Exported {
  int run_exit = -1, export_exit = -1;
  std::string run_err, export_err;  // what each command printed on stderr
  nlohmann::json runs;              // the exported runs (null if the export failed)
};

// Runs `sweep` in a folder named after `tag` under the temporary directory (removed afterwards)
// and exports its campaign (the sweep's "name").
inline Exported run_and_export(const std::string& tag, const nlohmann::json& sweep) {
  namespace fs = std::filesystem;
  using e2e_process::slurp;
  using e2e_process::spawn;
  using e2e_process::wait_for;
  const fs::path dir = fs::temp_directory_path() / ("granular_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.json") << sweep.dump(2);
  const std::string db = (dir / "campaign.db").string();
  Exported out;
  out.run_exit = wait_for(spawn({"run", (dir / "sweep.json").string(), "--db", db, "--jobs", "2"},
                                (dir / "run.out").string(), (dir / "run.err").string()));
  out.run_err = slurp((dir / "run.err").string());
  out.export_exit = wait_for(spawn({"export", "--db", db, "--campaign", sweep.at("name").get<std::string>(), "--format", "json"},
                                   (dir / "export.json").string(), (dir / "export.err").string()));
  out.export_err = slurp((dir / "export.err").string());
  if (out.export_exit == 0) out.runs = nlohmann::json::parse(slurp((dir / "export.json").string()));
  fs::remove_all(dir);
  return out;
}

}  // namespace e2e_campaign
