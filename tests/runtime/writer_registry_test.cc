// WriterRegistry: a node's named writers come back whole to a peer; a file that is cut,
// malformed, empty or an earlier run's is no answer (the peer looks again later).
#include <gtest/gtest.h>
#include <unistd.h>
#include <utime.h>

#include <filesystem>
#include <fstream>

#include "runtime/node/writer_registry.h"

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;

TEST(WriterRegistryTest, NamedWritersComeBackWholeAndBadFilesAreNoAnswer) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("registry_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const WriterRegistry registry(dir.string(), std::time(nullptr));
  EXPECT_FALSE(registry.Lookup(4).has_value()) << "not written yet";
  ASSERT_TRUE(registry.Publish(4, {0x1122334455667788ull, 1, ~0ull}).ok());
  const auto got = registry.Lookup(4);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, (std::vector<uint64_t>{0x1122334455667788ull, 1, ~0ull}));
  EXPECT_FALSE(registry.Lookup(5).has_value());

  auto write = [&](const std::string& text) { std::ofstream(registry.PathOf(5), std::ios::trunc) << text; };
  for (const std::string bad : {"v2v-writers 1\n0000000000000001\n",  // cut: no end
                                "v2v-writers 2\n0000000000000001\nend\n", "v2v-writers 1\nend\n",
                                "v2v-writers 1\n00000000000000zz\nend\n", "v2v-writers 1\n0000000000000000\nend\n",
                                "v2v-writers 1\n1\nend\n", "", "\x01\x02garbage"}) {
    write(bad);
    EXPECT_FALSE(registry.Lookup(5).has_value()) << "'" << bad << "'";
  }
  write("v2v-writers 1\n00000000000000ab\nend\n");
  EXPECT_TRUE(registry.Lookup(5).has_value());
  // An earlier run's file (written long before this node started) names writers gone since.
  const std::time_t old = std::time(nullptr) - 3600;
  const utimbuf times{old, old};
  ASSERT_EQ(::utime(registry.PathOf(5).c_str(), &times), 0);
  EXPECT_FALSE(registry.Lookup(5).has_value());
  EXPECT_FALSE(WriterRegistry("/proc/no_such_dir/x", 0).Publish(1, {1}).ok()) << "an unwritable directory is an error";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace v2v::runtime
