// The radio link, modelled in sim time (DESIGN.md: "a radio is a broadcast medium").
//
// A LinkModel belongs to one receiver. Every frame any sender broadcasts is submitted to
// it (the receiver hears every DDS sample on loopback); Advance(now) settles, in ready-time
// order, every frame that became ready before now - settle, and returns for each whether
// and when it arrives at this receiver, or why it is lost. Because frames are settled in
// sim-time order and every random draw comes from a hash of (seed, sender, receiver, seq),
// the outcome is independent of host speed and of the order DDS delivered the samples.
//
// Policies (LinkOptions::policy):
//  - ideal: arrival = ready time, nothing lost;
//  - radio: broadcast range cut-off; rate from a rate-vs-distance table (airtime =
//    bits / rate); one shared channel per receiver — frames from senders within carrier-
//    sense range contend for airtime FIFO, and a sender whose queue already holds
//    `queue_limit` frames drops its oldest; access latency + Gaussian jitter; loss from a
//    distance-dependent packet error rate applied to each fragment, optionally bursty
//    (Gilbert–Elliott, per link);
//  - trace: replay per-(sender, receiver, seq) delay and loss from a file.
// DDS reliability on loopback never hides modelled loss: the model decides delivery.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"

namespace v2v::runtime {

enum class LinkPolicy : uint8_t { kIdeal = 0, kRadio = 1, kTrace = 2 };

struct LinkOptions {
  LinkPolicy policy = LinkPolicy::kRadio;
  uint64_t seed = 1;
  double range_m = 70.0;                  // broadcast range
  double carrier_sense_range_m = 140.0;   // senders this close to the receiver share its channel
  // (distance m, rate Mbps), linearly interpolated, clamped at the ends. DSRC-like: 802.11p
  // rates 3-27 Mbps, ~25 Mbps at 120 m (V2VNet paper).
  std::vector<std::pair<double, double>> rate_table{{0.0, 27.0}, {120.0, 25.0}, {200.0, 12.0}, {300.0, 3.0}};
  double rate_scale = 1.0;                // multiplies the table (stress tests)
  double access_latency_s = 0.002;        // MAC access + propagation
  double jitter_sigma_s = 0.0005;
  int queue_limit = 2;                    // frames waiting per sender before drop-oldest
  int fragment_bytes = 1400;              // PER applies per fragment
  double per_near = 0.0;                  // fragment error rate at 0 m
  double per_at_range = 0.0005;           // fragment error rate at range_m (quadratic in between)
  bool gilbert_elliott = false;           // bursty loss
  double ge_p_good_to_bad = 0.01, ge_p_bad_to_good = 0.3, ge_loss_bad = 0.5;
  std::string trace_file;                 // for policy trace: lines "sender receiver seq delay_s lost(0/1)"
  double settle_s = 0.0;                  // frames must be this old before they are settled
};

StatusOr<LinkPolicy> ParseLinkPolicy(const std::string& name);  // ideal | radio | trace

// One broadcast frame as the receiver learns of it.
struct Transmission {
  uint32_t sender = 0;
  uint64_t seq = 0;
  int64_t ready_ns = 0;  // sim time the frame was ready to send
  size_t bytes = 0;
  Eigen::Vector2d sender_position = Eigen::Vector2d::Zero();
};

enum class LinkDrop : uint8_t { kNone = 0, kOutOfRange = 1, kQueueOverflow = 2, kLost = 3 };
const char* LinkDropName(LinkDrop d);

struct LinkOutcome {
  uint32_t sender = 0;
  uint64_t seq = 0;
  bool delivered = false;
  LinkDrop drop = LinkDrop::kNone;
  int64_t tx_start_ns = 0;
  int64_t arrival_ns = 0;   // sim time the frame is fully received (if delivered)
  double rate_mbps = 0.0;
};

class LinkModel {
 public:
  virtual ~LinkModel() = default;
  // The receiver's position when frames reach it (updated every sweep).
  virtual void SetReceiverPosition(const Eigen::Vector2d& p) = 0;
  virtual void Submit(const Transmission& t) = 0;
  // Settles frames ready before now_ns - settle and returns their outcomes, ready order.
  virtual std::vector<LinkOutcome> Advance(int64_t now_ns) = 0;
};

// Rate (Mbps) at distance d from the options' table (0 outside the broadcast range).
double RateAtDistance(const LinkOptions& o, double distance_m);
// Fragment error rate at distance d.
double FragmentErrorRate(const LinkOptions& o, double distance_m);

// kInvalidArgument for inconsistent options; kNotFound / kDataLoss for a bad trace file.
StatusOr<std::unique_ptr<LinkModel>> CreateLinkModel(const LinkOptions& options, uint32_t receiver_id);

}  // namespace v2v::runtime
