#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

namespace v2v {
namespace {

TEST(AtomicFileTest, WritesAndReadsBack) {
  const std::string path = testing::TempDir() + "atomic_" + std::to_string(::getpid()) + ".bin";
  ASSERT_TRUE(WriteFileAtomically(path, std::string("abc\0def", 7)).ok());
  auto r = ReadFile(path);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->size(), 7u);
  std::remove(path.c_str());
}

TEST(AtomicFileTest, FailedWriterLeavesNothingBehind) {
  const std::string path = testing::TempDir() + "atomic_fail_" + std::to_string(::getpid()) + ".bin";
  const Status s = WriteViaTempFile(path, [](const std::string& tmp) {
    WriteFileAtomically(tmp, "partial").ok();
    return IoError("encoder failed");
  });
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(::getpid())));
}

TEST(AtomicFileTest, UnwritableDirectoryIsIoError) {
  const Status s = WriteFileAtomically("/nonexistent-dir/x.json", "{}");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("/nonexistent-dir/x.json"), std::string::npos);
}

TEST(AtomicFileTest, MissingFileIsNotFound) {
  EXPECT_EQ(ReadFile("/nonexistent-dir/none").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace v2v
