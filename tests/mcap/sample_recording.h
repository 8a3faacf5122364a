// A small deterministic recording for the MCAP suites (mcap_test.cc, mcap_js_test.cc).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mcap/mcap_writer.h"

namespace v2v::mcap {

// A small recording: two schemas, three channels, `n` messages of varied sizes and contents.
inline std::vector<Message> WriteSample(const std::string& path, const WriterOptions& o, int n) {
  auto w = McapWriter::Open(path, o);
  EXPECT_TRUE(w.ok()) << w.status().message();
  const uint16_t idl = (*w)->AddSchema("v2v::FeatureFrame", "omgidl", "module v2v { struct FeatureFrame { long seq; }; };").value();
  const uint16_t json = (*w)->AddSchema("status", "jsonschema", R"({"type":"object"})").value();
  std::vector<uint16_t> channels = {(*w)->AddChannel(idl, "v2v_features", "cdr", {{"vendor", "cyclone"}}).value(),
                                    (*w)->AddChannel(json, "/vehicle_1/status", "json").value(),
                                    (*w)->AddChannel(0, "raw", "").value()};
  std::vector<Message> written;
  for (int i = 0; i < n; ++i) {
    Message m;
    m.channel_id = channels[static_cast<size_t>(i % 3)];
    m.sequence = static_cast<uint32_t>(i);
    m.log_time = 1'000'000'000ull + static_cast<uint64_t>(i) * 33'000'000ull;
    m.publish_time = m.log_time - 1000;
    m.data.resize(static_cast<size_t>((i * 37) % 700));
    for (size_t k = 0; k < m.data.size(); ++k) m.data[k] = static_cast<char>((k * 131 + static_cast<size_t>(i)) & 0xFF);
    EXPECT_TRUE((*w)->Write(m).ok());
    written.push_back(m);
  }
  EXPECT_TRUE((*w)->Close().ok());
  return written;
}

}  // namespace v2v::mcap
