// Writes the committed seed corpora (fuzz/corpus/<target>/): small valid inputs of every
// kind each target parses, so fuzzing starts from deep inside the formats.
// Usage: make_seed_corpus OUT_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "compression/rans_coder.h"
#include "mcap/mcap_writer.h"
#include "runtime/transport/cdr.h"

namespace fs = std::filesystem;
using namespace v2v::compression;

static void Write(const fs::path& dir, const std::string& name, uint8_t prefix, const std::vector<uint8_t>& body,
                  int prefix_bytes = 1, uint8_t prefix2 = 0) {
  fs::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary);
  f.put(static_cast<char>(prefix));
  if (prefix_bytes > 1) f.put(static_cast<char>(prefix2));
  f.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  std::mt19937 rng(1);
  FeatureMap m{3, 4, 4, std::vector<float>(48)};
  for (auto& v : m.data) v = (rng() % 3 == 0) ? static_cast<float>(rng() % 100) / 10 : 0.0f;
  const auto raw = MakeRawCodec()->Encode(m).value();
  const auto qz = MakeQuantZstdCodec()->Encode(m).value();
  Write(out / "fuzz_container", "raw_sealed", 1, raw);
  Write(out / "fuzz_container", "quantzstd_sealed", 1, qz);
  Write(out / "fuzz_container", "quantzstd_crc", 0, qz);

  const auto t0 = MakeCdfTable({0.97, 0.01, 0.01}, -1).value();
  const auto t1 = MakeCdfTable(std::vector<double>(300, 1.0 / 300), -150).value();
  for (int count_code : {0, 1, 3}) {
    const size_t count = 1 + (static_cast<size_t>(count_code) << 4);
    RansEncoder enc;
    for (size_t i = 0; i < count; ++i) {
      const bool wide = (i * 7 + 5) % 2 == 1;
      enc.Put(wide ? static_cast<int32_t>(rng() % 300) - 150 : (rng() % 50 == 0 ? 999 : 0), wide ? t1 : t0);
    }
    Write(out / "fuzz_rans", "stream_" + std::to_string(count_code), static_cast<uint8_t>(count_code), enc.Finish(), 2, 5);
  }

  std::vector<LidarPoint> pts(17);
  for (auto& p : pts) p = {static_cast<float>(rng() % 1000) / 10, static_cast<float>(rng() % 1000) / 10, 1.0f, 0.5f};
  const auto draco = EncodeLidarDraco(pts).value();
  Write(out / "fuzz_draco", "container", 1, draco, 2, 1);
  // Raw Draco buffer (section 1 of the container) for 17 points: prefix byte 1 -> 1 + (1 << 4).
  const std::vector<uint8_t> buffer(draco.begin() + 52 + 6, draco.end());
  Write(out / "fuzz_draco", "buffer", 0, buffer, 2, 1);
  // MCAP recordings: stored and zstd chunks, several chunks each (messages of every channel).
  fs::create_directories(out / "fuzz_mcap");
  for (const auto& [name, compression] : {std::pair{"stored", v2v::mcap::Compression::kNone}, std::pair{"zstd", v2v::mcap::Compression::kZstd}}) {
    v2v::mcap::WriterOptions o;
    o.compression = compression;
    o.chunk_bytes = 256;
    auto w = v2v::mcap::McapWriter::Open((out / "fuzz_mcap" / name).string(), o).value();
    const uint16_t schema = w->AddSchema("v2v::DetectionFrame", "omgidl", "module v2v { struct D { long a; }; };").value();
    const uint16_t a = w->AddChannel(schema, "v2v_detections", "cdr", {{"k", "v"}}).value();
    const uint16_t b = w->AddChannel(0, "status", "json").value();
    for (uint32_t i = 0; i < 12; ++i) {
      const std::string payload(20 + i * 7, static_cast<char>('a' + i));
      (void)w->Write(i % 2 ? a : b, i, 1000 + i * 100, 1000 + i * 100, payload.data(), payload.size());
    }
    (void)w->Close();
  }
  // CDR samples of each v2v kind (first byte: the kind).
  {
    namespace rt = v2v::runtime;
    rt::FrameHeader h;
    h.sender_id = 3, h.seq = 9, h.sweep_start_ns = 123456789;
    rt::FeatureFrame f;
    f.header = h, f.codec_id = 1, f.channels = 3, f.height = 4, f.width = 4, f.bitstream = qz;
    rt::LidarFrame l;
    l.header = h, l.num_points = 2, l.payload = std::vector<uint8_t>(32, 7);
    rt::DetectionFrame d;
    d.header = h, d.detections.resize(2);
    d.detections[1].score = 0.5f;
    const rt::FleetControl c{0, 1000, 1.0, 5};
    const std::pair<const char*, rt::AnyMessage> samples[] = {{"features", f}, {"lidar", l}, {"detections", d}, {"control", c}};
    for (const auto& [name, sample] : samples)
      Write(out / "fuzz_cdr", name, static_cast<uint8_t>(sample.index()), rt::EncodeCdr(sample).value());
  }
  std::printf("seed corpora written to %s\n", out.c_str());
  return 0;
}
