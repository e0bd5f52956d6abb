#pragma once
// Where `granular serve` finds the dashboard by default.
#include <string>

namespace granular::server {

// <prefix>/share/granular/web when this binary is installed as <prefix>/bin/granular
// (cmake --install), else the web/ folder of the source tree it was built from.
std::string default_web_root();

}  // namespace granular::server
