#include "store/build_info.hpp"

#include "granular_git_version.hpp"  // generated at build time: GRANULAR_GIT_VERSION

namespace granular::store {

std::string_view code_version() { return GRANULAR_GIT_VERSION; }
std::string_view compiler_flags() { return GRANULAR_COMPILER_FLAGS; }

}  // namespace granular::store
