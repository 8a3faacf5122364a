// Where the shipped weights are found, from any working directory. Every default weights
// path is written "deploy/models/<model>/<file>" (the source tree's layout). Such a path
// resolves to the first that exists of
//   1. $V2V_MODELS_DIR/<model>/<file>   (`v2v --models-dir D` sets it, so nodes inherit it)
//   2. deploy/models/<model>/<file>     relative to the working directory (a checkout)
//   3. <the running binary's dir>/../share/v2v/models/<model>/<file>   (an installed binary)
//   4. <the configured install prefix>/share/v2v/models/<model>/<file>
//   5. <the source tree this binary was built from>/deploy/models/<model>/<file>
// and, when none exists, stays as given (so the error names what was asked for). Any other
// path is used as given.
#pragma once

#include <string>

namespace v2v {

inline constexpr const char* kModelsPrefix = "deploy/models/";
inline constexpr const char* kModelsDirEnv = "V2V_MODELS_DIR";

std::string ResolveModelPath(const std::string& path);

}  // namespace v2v
