#include "runtime/node/writer_registry.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace v2v::runtime {

namespace fs = std::filesystem;

std::string WriterRegistry::PathOf(uint32_t id) const { return (fs::path(dir_) / ("writers_" + std::to_string(id) + ".txt")).string(); }

Status WriterRegistry::Publish(uint32_t id, const std::vector<uint64_t>& writers) const {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) return IoError("writer registry: cannot create " + dir_ + ": " + ec.message());
  const std::string path = PathOf(id), tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "v2v-writers 1\n";
    char hex[32];
    for (uint64_t w : writers) {
      std::snprintf(hex, sizeof(hex), "%016" PRIx64 "\n", w);
      out << hex;
    }
    out << "end\n";
    out.close();
    if (!out) return IoError("writer registry: cannot write " + tmp);
  }
  fs::rename(tmp, path, ec);
  if (ec) return IoError("writer registry: cannot rename " + tmp + ": " + ec.message());
  return Status::Ok();
}

std::optional<std::vector<uint64_t>> WriterRegistry::Lookup(uint32_t id) const {
  const std::string path = PathOf(id);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > 4096) return std::nullopt;
  if (static_cast<double>(st.st_mtime) < static_cast<double>(not_before_) - kStaleS) return std::nullopt;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line) || line != "v2v-writers 1") return std::nullopt;
  std::vector<uint64_t> writers;
  while (std::getline(in, line)) {
    if (line == "end") return writers.empty() ? std::nullopt : std::optional(writers);
    if (line.size() != 16 || line.find_first_not_of("0123456789abcdef") != std::string::npos) return std::nullopt;
    const uint64_t w = std::stoull(line, nullptr, 16);
    if (w == 0) return std::nullopt;
    writers.push_back(w);
  }
  return std::nullopt;  // cut: no "end"
}

}  // namespace v2v::runtime
