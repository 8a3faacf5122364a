#include "core/model_paths.h"

#include <cstdlib>
#include <filesystem>

#include "core/executable_path.h"

#ifndef V2V_INSTALL_MODELS_DIR
#define V2V_INSTALL_MODELS_DIR ""
#endif
#ifndef V2V_SOURCE_MODELS_DIR
#define V2V_SOURCE_MODELS_DIR ""
#endif

namespace v2v {
namespace {

// <dir of the running executable>/../share/v2v/models: an installed binary's own prefix,
// wherever the tree was installed (cmake --install --prefix P, moved later or not).
std::string ExecutableModelsDir() {
  const std::filesystem::path exe = ExecutablePath();
  if (exe.empty()) return "";
  return (exe.parent_path().parent_path() / "share" / "v2v" / "models").string();
}

}  // namespace

std::string ResolveModelPath(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string prefix = kModelsPrefix;
  if (path.compare(0, prefix.size(), prefix) != 0) return path;
  const std::string rest = path.substr(prefix.size());
  const char* env = std::getenv(kModelsDirEnv);
  std::error_code ec;
  static const std::string exe_models = ExecutableModelsDir();
  for (const std::string& candidate :
       {env && *env ? (fs::path(env) / rest).string() : std::string(), path,
        exe_models.empty() ? std::string() : (fs::path(exe_models) / rest).string(),
        *V2V_INSTALL_MODELS_DIR ? (fs::path(V2V_INSTALL_MODELS_DIR) / rest).string() : std::string(),
        *V2V_SOURCE_MODELS_DIR ? (fs::path(V2V_SOURCE_MODELS_DIR) / rest).string() : std::string()})
    if (!candidate.empty() && fs::exists(candidate, ec)) return candidate;
  return path;
}

}  // namespace v2v
