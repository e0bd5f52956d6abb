#pragma once
// What this binary was built from and how: recorded with every run's provenance, answered by
// `granular --version` and GET /api/health.
#include <string_view>

namespace granular::store {

// `git describe --always --dirty --tags` when the binary was built (not when it was configured).
std::string_view code_version();
// Compiler, its version, the build type and the flags the engine was compiled with.
std::string_view compiler_flags();

}  // namespace granular::store
