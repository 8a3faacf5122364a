// Outside code using the installed v2v libraries only (headers from include/v2v, archives
// from lib, weights from share/v2v/models): a coded message as the fleet sends it travels as a
// FeatureFrame from a Cyclone DDS writer to a Fast DDS reader in this process, is validated
// as a node validates it, and decoded with the shipped learned codec. Prints
//   decoded crc32c 0x........
// (CRC-32C of the decoded floats), which the test compares with `v2v codec inspect` from
// the build tree. A corrupted copy must be refused by validation and by the decoder.
//
// usage: receive_and_decode MESSAGE.v2vb
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "compression/bitstream_container.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "runtime/qos.h"
#include "runtime/transport/transport.h"
#include "runtime/validation.h"

namespace {

using namespace v2v;

int Fail(const std::string& what) {
  std::fprintf(stderr, "receive_and_decode: %s\n", what.c_str());
  return 1;
}

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return Fail("usage: receive_and_decode MESSAGE.v2vb");
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) return Fail(std::string("cannot open ") + argv[1]);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  compression::ContainerError cerr;
  auto view = compression::ParseContainer(bytes.data(), bytes.size(), &cerr);
  if (!view.ok()) return Fail("container: " + view.status().message());
  if (view->header.codec != compression::CodecId::kLearnedHyperprior) return Fail("not a learned-codec message");

  runtime::FeatureFrame sent;
  sent.header.sender_id = 7;
  sent.header.seq = 1;
  sent.header.sweep_start_ns = NowNs();
  sent.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedHyperprior);
  sent.codec_version = 0;
  sent.channels = view->header.tensor.c;
  sent.height = view->header.tensor.h;
  sent.width = view->header.tensor.w;
  sent.bitstream = bytes;
  sent.crc32c = Crc32c(bytes.data(), bytes.size());

  // Over real DDS, one vendor to the other (both are in the installed runtime archive).
  auto cyclone = runtime::CreateTransport(runtime::Vendor::kCyclone);
  auto fastdds = runtime::CreateTransport(runtime::Vendor::kFastDds);
  if (!cyclone.ok()) return Fail("cyclone: " + cyclone.status().message());
  if (!fastdds.ok()) return Fail("fastdds: " + fastdds.status().message());
  const std::string topic = "v2v_consumer_" + std::to_string(::getpid());
  auto writer = (*cyclone)->CreateWriter(runtime::TopicKind::kFeatureFrame, topic, runtime::SensorStreamQos());
  auto reader = (*fastdds)->CreateReader(runtime::TopicKind::kFeatureFrame, topic, runtime::SensorStreamQos());
  if (!writer.ok()) return Fail("writer: " + writer.status().message());
  if (!reader.ok()) return Fail("reader: " + reader.status().message());
  std::vector<runtime::Received> got;
  // Best effort, as on the radio: publish each 50 ms until one arrives (30 s at most).
  for (int i = 0; i < 600 && got.empty(); ++i) {
    if ((*writer)->GetStatus().matched > 0) {
      const Status st = (*writer)->Publish(sent);
      if (!st.ok()) return Fail("publish: " + st.message());
    }
    if ((*reader)->WaitForData(50'000'000)) {
      auto n = (*reader)->Take(&got);
      if (!n.ok()) return Fail("take: " + n.status().message());
    }
  }
  if (got.empty()) return Fail("no sample arrived over DDS in 30 s");
  const auto* frame = std::get_if<runtime::FeatureFrame>(&got.front().message);
  if (!frame) return Fail("received a sample that is not a FeatureFrame");

  runtime::ValidationLimits limits;
  limits.self_id = 1;
  const runtime::RejectReason r = runtime::ValidateFeatureFrame(*frame, limits, NowNs());
  if (r != runtime::RejectReason::kNone) return Fail(std::string("valid frame rejected: ") + runtime::RejectReasonName(r));

  auto codec = compression::LoadLearnedCodec(std::string(V2V_INSTALLED_MODELS_DIR) + "/codec_joint/model.pt");
  if (!codec.ok()) return Fail("codec: " + codec.status().message());
  auto map = (*codec)->Decode(frame->bitstream.data(), frame->bitstream.size());
  if (!map.ok()) return Fail("decode: " + map.status().message());
  if (map->channels != static_cast<int>(frame->channels) || map->height != static_cast<int>(frame->height) ||
      map->width != static_cast<int>(frame->width))
    return Fail("decoded shape differs from the frame's");

  // A bit flipped on the way: validation says bad_crc; the decoder, given it anyway, must
  // return an error or a map of the same shape — never crash.
  runtime::FeatureFrame bad = *frame;
  bad.bitstream[bad.bitstream.size() / 2] ^= 0x10;
  if (runtime::ValidateFeatureFrame(bad, limits, NowNs()) != runtime::RejectReason::kBadCrc)
    return Fail("a corrupted frame was not refused as bad_crc");
  auto bad_map = (*codec)->Decode(bad.bitstream.data(), bad.bitstream.size());
  if (bad_map.ok() && bad_map->Elements() != map->Elements()) return Fail("corrupted decode changed the shape");
  auto cut = (*codec)->Decode(frame->bitstream.data(), frame->bitstream.size() / 2);
  if (cut.ok()) return Fail("a truncated message decoded");

  std::printf("received %zu bytes over DDS (cyclone -> fastdds), valid, decoded %dx%dx%d\n", frame->bitstream.size(),
              map->channels, map->height, map->width);
  std::printf("decoded crc32c 0x%08x\n",
              Crc32c(reinterpret_cast<const uint8_t*>(map->data.data()), map->data.size() * sizeof(float)));
  return 0;
}
