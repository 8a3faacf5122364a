// A rogue participant built from idl/v2v_messages.idl alone (Cyclone DDS C API, idlc types; no
// v2v library): it listens to a fleet's FeatureFrames and publishes forgeries of one attack
// class on the same topic, as an outsider — or an insider with a plain DDS stack — could.
//   usage: idl_attacker_cyclone CLASS SECONDS TOPIC FLEET_IDS [RATE_HZ]
//   CLASS: flood | prestart | replay | spoof | oversize | malformed | all (each in turn)
//   FLEET_IDS: comma-separated sender ids to speak for; RATE_HZ: forgeries per second (200)
// Classes (issue 25):
//   flood      random payloads of a heard frame's size, correct CRC, a fleet id, the next seqs,
//              plausible time and pose: valid in every respect a receiver can check alone
//   prestart   before the fleet's first frame: each id's first seqs at sweep start 0, the origin
//   replay     a sender's first payload under its newest header (same seq), and under the next
//   spoof      another sender's payload as this sender's next frame, plausible in time and place
//   oversize   4,000,000 bytes with a correct CRC under a current header (at most 2 per second:
//              more would be the flood's job and saturate loopback)
//   malformed  bad CRC, empty, wrong version, unknown codec, wrong shape, unknown sender,
//              non-finite pose, from the future — in turn
// Prints "attacker: sent N" and per class counts at the end. CYCLONEDDS_URI selects the config.
#include <boost/crc.hpp>  // CRC-32C: no packaged crc32c library in Debian bookworm

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "dds/dds.h"
#include "v2v_messages.h"

namespace {

uint32_t Crc32c(const std::vector<uint8_t>& b) {
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(b.data(), b.size());
  return crc.checksum();
}

// What was heard of one sender: its newest frame (header, shape, payload) and its first payload.
struct Heard {
  v2v_FrameHeader header{};
  uint16_t codec_id = 0, codec_version = 0;
  uint32_t channels = 0, height = 0, width = 0;
  std::vector<uint8_t> newest, first;
  int64_t period_ns = 100'000'000;  // from two consecutive frames once heard
};

struct Forgery {
  v2v_FrameHeader header{};
  uint16_t codec_id = 0, codec_version = 0;
  uint32_t channels = 0, height = 0, width = 0, crc = 0;
  std::vector<uint8_t> payload;
};

int Publish(dds_entity_t writer, const Forgery& f) {
  v2v_FeatureFrame c{};
  c.header = f.header;
  c.codec_id = f.codec_id, c.codec_version = f.codec_version;
  c.channels = f.channels, c.height = f.height, c.width = f.width, c.crc32c = f.crc;
  c.bitstream._length = c.bitstream._maximum = static_cast<uint32_t>(f.payload.size());
  c.bitstream._buffer = const_cast<uint8_t*>(f.payload.data());
  c.bitstream._release = false;
  return dds_write(writer, &c) == DDS_RETCODE_OK;
}

// A copy of what `h` last sent, as the next frame `ahead` periods on.
Forgery Next(const Heard& h, int ahead) {
  Forgery f;
  f.header = h.header;
  f.header.seq += static_cast<uint64_t>(ahead);
  f.header.sweep_start_ns += ahead * h.period_ns;
  f.codec_id = h.codec_id, f.codec_version = h.codec_version;
  f.channels = h.channels, f.height = h.height, f.width = h.width;
  f.payload = h.newest;
  f.crc = Crc32c(f.payload);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: %s flood|prestart|replay|spoof|oversize|malformed|all SECONDS TOPIC FLEET_IDS [RATE_HZ]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  const std::vector<std::string> classes = {"flood", "prestart", "replay", "spoof", "oversize", "malformed"};
  if (mode != "all" && std::find(classes.begin(), classes.end(), mode) == classes.end()) {
    std::fprintf(stderr, "unknown attack class '%s'\n", mode.c_str());
    return 2;
  }
  const dds_time_t end = dds_time() + static_cast<dds_time_t>(std::atof(argv[2]) * 1e9);
  std::vector<uint32_t> ids;
  for (char* p = argv[4]; *p;) {
    ids.push_back(static_cast<uint32_t>(std::strtoul(p, &p, 10)));
    if (*p == ',') ++p;
    else if (*p) return std::fprintf(stderr, "bad FLEET_IDS\n"), 2;
  }
  if (ids.empty()) return std::fprintf(stderr, "no FLEET_IDS\n"), 2;
  const double rate = argc == 6 ? std::atof(argv[5]) : 200.0;
  if (!(rate > 0 && rate <= 100000)) return std::fprintf(stderr, "bad RATE_HZ\n"), 2;

  const dds_entity_t participant = dds_create_participant(DDS_DOMAIN_DEFAULT, nullptr, nullptr);
  if (participant < 0) return std::fprintf(stderr, "participant: %s\n", dds_strretcode(participant)), 1;
  const dds_entity_t topic = dds_create_topic(participant, &v2v_FeatureFrame_desc, argv[3], nullptr, nullptr);
  if (topic < 0) return std::fprintf(stderr, "topic: %s\n", dds_strretcode(topic)), 1;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  dds_qset_deadline(qos, DDS_MSECS(250));  // what the fleet's readers request (deploy/dds/README.md)
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0 || writer < 0) return std::fprintf(stderr, "reader/writer failed\n"), 1;

  std::map<uint32_t, Heard> heard;
  std::map<std::string, long> sent;
  std::mt19937_64 rng(7);
  const dds_duration_t tick = static_cast<dds_duration_t>(1e9 / rate);
  long k = 0;
  dds_time_t next_oversize = 0;
  for (dds_time_t next = dds_time(); dds_time() < end; next += tick, ++k) {
    // Listen: the newest genuine frame of each sender (the reader ignores our own writer).
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    dds_return_t n;
    while ((n = dds_take(reader, samples, infos, 16, 16)) > 0) {
      for (int i = 0; i < n; ++i) {
        const auto* f = static_cast<const v2v_FeatureFrame*>(samples[i]);
        if (!infos[i].valid_data) continue;
        Heard& h = heard[f->header.sender_id];
        if (!h.newest.empty() && f->header.seq == h.header.seq + 1 && f->header.sweep_start_ns > h.header.sweep_start_ns)
          h.period_ns = f->header.sweep_start_ns - h.header.sweep_start_ns;
        if (!h.newest.empty() && f->header.seq <= h.header.seq) continue;
        h.header = f->header;
        h.codec_id = f->codec_id, h.codec_version = f->codec_version;
        h.channels = f->channels, h.height = f->height, h.width = f->width;
        h.newest.assign(f->bitstream._buffer, f->bitstream._buffer + f->bitstream._length);
        if (h.first.empty()) h.first = h.newest;
      }
      dds_return_loan(reader, samples, n);
    }
    const std::string cls = mode == "all" ? classes[static_cast<size_t>(k) % classes.size()] : mode;
    const uint32_t id = ids[static_cast<size_t>(k / static_cast<long>(classes.size())) % ids.size()];
    auto it = heard.find(id);
    const bool started = !heard.empty();
    std::vector<Forgery> out;
    if (cls == "prestart") {
      if (!started) {
        Forgery f;
        f.header.sender_id = id;
        f.header.seq = static_cast<uint64_t>(k % 4);
        f.header.pose.qw = 1;
        f.header.version_major = 1;
        f.codec_id = 2, f.channels = 32, f.height = 100, f.width = 250;
        f.payload.assign(1000, 0x5a);
        f.crc = Crc32c(f.payload);
        out.push_back(f);
      }
    } else if (it != heard.end()) {
      const Heard& h = it->second;
      if (cls == "flood") {
        Forgery f = Next(h, 1 + static_cast<int>(rng() % 3));
        for (uint8_t& b : f.payload) b = static_cast<uint8_t>(rng());
        f.crc = Crc32c(f.payload);
        out.push_back(f);
      } else if (cls == "replay") {
        Forgery now = Next(h, 0), ahead = Next(h, 1);
        now.payload = ahead.payload = h.first;
        now.crc = ahead.crc = Crc32c(h.first);
        out.push_back(now);
        out.push_back(ahead);
      } else if (cls == "spoof") {
        Forgery f = Next(h, 1);
        for (const auto& [other, o] : heard)
          if (other != id) f.payload = o.newest;
        f.crc = Crc32c(f.payload);
        out.push_back(f);
      } else if (cls == "oversize" && dds_time() >= next_oversize) {
        next_oversize = dds_time() + DDS_MSECS(500);
        Forgery f = Next(h, 1);
        f.payload.assign(4'000'000, 0x11);
        f.crc = Crc32c(f.payload);
        out.push_back(f);
      } else if (cls == "malformed") {
        Forgery f = Next(h, 1);
        switch ((k / static_cast<long>(classes.size())) % 8) {
          case 0: f.crc ^= 1; break;
          case 1: f.payload.clear(), f.crc = Crc32c(f.payload); break;
          case 2: f.header.version_major = 9; break;
          case 3: f.codec_id = 77; break;
          case 4: f.channels = 0; break;
          case 5: f.header.sender_id = 999; break;
          case 6: f.header.pose.x = NAN; break;
          default: f.header.sweep_start_ns += 60'000'000'000ll; break;
        }
        out.push_back(f);
      }
    }
    for (const Forgery& f : out) sent[cls] += Publish(writer, f);
    const dds_time_t now = dds_time();
    if (next > now) dds_sleepfor(next - now);
  }
  long total = 0;
  for (const auto& [cls, c] : sent) total += c;
  std::printf("attacker: sent %ld", total);
  for (const auto& [cls, c] : sent) std::printf(" %s %ld", cls.c_str(), c);
  std::printf(" (heard %zu senders)\n", heard.size());
  dds_delete(participant);
  return 0;
}
