// V2VNet's cross-vehicle aggregation (Wang et al. 2020, Algorithm 1) in libtorch. Include
// from .cc files only (torch headers are slow to compile).
//
// Receiver k fuses its own z_k with the decoded z_i of its senders:
//   1. h_i(0) = DelayCompensation(z_i, dt_i) || 0  (every node; dt = 0 for the receiver);
//   2. L rounds: m_{i->j} = MessageNet(T(h_i, T_j_i), h_j) * M_{i->j}, where T warps by the
//      relative pose (bev_warp.h) and M is the overlap mask;
//   3. the mask-aware mean over the neighbours that cover each cell, then a ConvGRU update
//      whose hidden state is the node state and persists across rounds;
//   4. z_k = z_k(0) + OutputMlp(h_k) (1 x 1 convs), for the output network.
// Topology "full" updates every node each round (the paper's graph, O(N^2) messages);
// "star" updates only the receiver, senders keep h_i(0) (O(N), the default: the full graph
// does not fit the one-core budget). Cells no sender covers get a zero message, so with no
// senders — or only senders outside the overlap — the result is the receiver's own-only path.
//
// Cost choices (one CPU core must fuse 6 messages): the message CNN's first layer on the
// concatenation [T(h_i), h_j] is split into two 1 x 1 convs (the h_j half is computed once
// per node and round), spatial context comes from a depthwise 3 x 3, and the GRU gates are
// 1 x 1 convs.
// One addition to the paper: the message CNN also sees the relative pose. A sender's
// features encode headings and box offsets in its own frame and from its own cell centres;
// warping moves them but cannot rotate what they encode or shift the offsets by where the
// receiver's cells sample the sender's grid, and the frozen backbone cannot make them
// invariant. Always: (cos, sin) of the relative heading as a learned per-channel bias. With
// `sender_geometry`: the sender half's 1 x 1 weights are steered by the heading,
// W0 + cos·W1 + sin·W2 (a linear map can then rotate an encoded vector; mixed once per
// sender, so the cost is one conv), and the per-cell sub-cell offset of the sample point
// (bev_warp.h) enters through a 2-channel 1 x 1 conv. Both start at zero, so a model
// trained without them is the starting point of one trained with them.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/se2.h"
#include "perception/bev_grid.h"

namespace v2v::aggregation {

struct V2VNetConfig {
  int z_channels = 64;
  int state_extra = 16;       // zero channels appended to widen the node state
  int message_channels = 64;
  int rounds = 2;             // L
  bool full_graph = false;    // false: star topology (only the receiver's node updates)
  bool sender_geometry = false;  // heading-steered sender weights + sub-cell offsets (above)
  int State() const { return z_channels + state_extra; }
};

// Delta t enters as a constant plane, in units of 0.1 s. The last conv starts at zero, so an
// untrained compensation is the identity.
struct DelayCompensationImpl : torch::nn::Module {
  explicit DelayCompensationImpl(int channels);
  torch::Tensor forward(const torch::Tensor& z, double dt_s);
  torch::nn::Conv2d mix_in{nullptr}, depthwise{nullptr}, mix_out{nullptr};
};
TORCH_MODULE(DelayCompensation);

struct MessageNetImpl : torch::nn::Module {
  MessageNetImpl(int state, int channels, bool sender_geometry);
  // The receiver half of the first layer, shared by all of a node's incoming messages.
  torch::Tensor ReceiverTerm(const torch::Tensor& h_j);
  // The sender half: its warped state, relative heading (radians, sender in receiver frame)
  // and sub-cell offsets (Warped::subcell_offset, same crop; unused without geometry).
  // Constant across rounds in the star topology, so computed once per sender there.
  torch::Tensor SenderTerm(const torch::Tensor& warped_h_i, double relative_heading, const torch::Tensor& subcell_offset);
  // One message: out(Hidden(sender_term, receiver_term)).
  torch::Tensor forward(const torch::Tensor& sender_term, const torch::Tensor& receiver_term);
  // The message before its last 1 x 1 conv (`out`), and that conv applied to a sum of them
  // masked (sum_i mask_i Hidden_i): equal to sum_i mask_i forward_i, with `out` run once.
  torch::Tensor Hidden(const torch::Tensor& sender_term, const torch::Tensor& receiver_term);
  torch::Tensor SumOfMessages(const torch::Tensor& masked_hidden_sum, const torch::Tensor& coverage);
  torch::nn::Conv2d from_sender{nullptr}, from_receiver{nullptr}, depthwise{nullptr}, out{nullptr};
  torch::nn::Linear from_heading{nullptr};
  // sender_geometry only (undefined / null otherwise).
  torch::Tensor steer_cos, steer_sin;   // channels x state x 1 x 1
  torch::nn::Conv2d from_offset{nullptr};
};
TORCH_MODULE(MessageNet);

struct ConvGruImpl : torch::nn::Module {
  ConvGruImpl(int input, int hidden);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& h);
  torch::nn::Conv2d gates{nullptr}, cand_x{nullptr}, cand_h{nullptr};
};
TORCH_MODULE(ConvGru);

// One received (already decoded) feature map.
struct WarpSampling;  // bev_warp.h

struct SenderInput {
  torch::Tensor z;   // 1 x C x OutRows x OutCols
  double dt_s = 0;   // receiver sweep start - sender sweep start
  Se2 T_k_i;         // sender frame in the receiver's frame
  // SamplingFor(T_k_i) at float32 when the caller has it already (SenderCellsRead's), so
  // forward does not compute it again; null: forward computes it.
  std::shared_ptr<const WarpSampling> sampling;
};

// Why a sender was left out (counted, never fused).
enum class SenderRejection { kBadShape = 0, kNonFinitePose, kBadDelay, kNoOverlap, kCount };
const char* SenderRejectionName(SenderRejection r);

struct AggregationStats {
  int fused = 0;
  int rejected[static_cast<int>(SenderRejection::kCount)] = {};
};

// Senders whose |dt| exceeds this are rejected (stale beyond any window the runtime allows).
constexpr double kMaxDelayS = 1.0;

// Rows [r0, r0 + rows) x columns [c0, c0 + cols) of a sender's z.
struct SenderCells {
  int64_t r0 = 0, rows = 0, c0 = 0, cols = 0;
};

struct V2VNetImpl : torch::nn::Module {
  V2VNetImpl(const V2VNetConfig& c, const perception::BevGrid& grid);
  // The only cells of a sender's z at T_k_i that forward's result depends on (star topology
  // with crop_to_overlap: what the receiver's overlap samples, + the delay compensation's
  // halo), so a receiver may decode just those. nullopt: all of them (full graph, no crop) —
  // or none matter (a pose that is not finite or overlaps nothing, which forward rejects).
  // `sampling`, when given, receives the warp it computed for T_k_i (for SenderInput::sampling).
  std::optional<SenderCells> SenderCellsRead(const Se2& T_k_i, std::shared_ptr<const WarpSampling>* sampling = nullptr) const;
  // z_self: 1 x C x OutRows x OutCols. Returns the updated z_k (same shape).
  torch::Tensor forward(const torch::Tensor& z_self, const std::vector<SenderInput>& senders,
                        AggregationStats* stats = nullptr);
  V2VNetConfig config;
  perception::BevGrid grid;
  DelayCompensation delay{nullptr};
  MessageNet message{nullptr};
  ConvGru gru{nullptr};
  torch::nn::Sequential output_mlp{nullptr};
  // Messages are computed only on the bounding box of each sender's overlap (plus the
  // depthwise conv's 1-cell halo) instead of the whole map; the result is the same, since
  // every op but the depthwise is per cell and cells outside the overlap are masked to 0.
  // In the star topology a sender's delay compensation likewise runs only on the sender
  // cells that box samples (+ its depthwise halo). Off: the whole map (tests and
  // benchmarks compare both).
  bool crop_to_overlap = true;
};
TORCH_MODULE(V2VNet);

}  // namespace v2v::aggregation
