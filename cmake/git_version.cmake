# Run at build time (the granular_git_version target): writes OUTPUT with the code version from
# `git describe`, and only when it changed. A commit therefore updates the version without
# reconfiguring, and an unchanged one rebuilds nothing. Outside a git checkout: FALLBACK.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY "${SOURCE_DIR}"
                OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE failed ERROR_QUIET)
if(failed OR NOT version)
  set(version "${FALLBACK}")
endif()
set(text "// Generated at build time by cmake/git_version.cmake; do not edit.\n#pragma once\n#define GRANULAR_GIT_VERSION \"${version}\"\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
