// Pairwise BEV transforms for V2VNet's message passing (libtorch; include from .cc files
// only): warp a sender's feature map into the receiver's frame by their relative pose, the
// mask of the two fields of view's overlap, and the mask-aware mean over senders.
//
// Geometry: both maps live on the same BevGrid at z resolution (rows along x, columns along
// y, cell centres at OutCellX/OutCellY). T_k_i is the sender's frame in the receiver's frame
// (p_k = T_k_i * p_i, runtime::FusedFrame::relative_pose). Receiver cell c takes the
// sender's value at p_i = T_k_i^-1 * centre(c), bilinearly interpolated (affine_grid +
// grid_sample, align_corners = false, border-clamped, then zeroed outside); mask(c) = 1 exactly when p_i lies
// inside the sender's grid.
#pragma once

#include <torch/torch.h>

#include "core/se2.h"
#include "perception/bev_grid.h"

namespace v2v::aggregation {

// The 2 x 3 affine_grid matrix (normalised receiver coordinates -> normalised sender ones).
torch::Tensor WarpTheta(const Se2& T_k_i, const perception::BevGrid& grid);

struct Warped {
  torch::Tensor features;  // N x C x H x W in the receiver's frame
  torch::Tensor mask;      // N x 1 x H x W, 1 inside the overlap
  // N x 2 x H x W: where receiver cell c's sample point p_i falls relative to the nearest
  // sender cell centre, in sender cells, rotated into the receiver's frame (x, y); each
  // component in [-0.5, 0.5]·√2, 0 outside the overlap. A sender's features encode box
  // offsets from its own cell centres; this is the shift the warp adds to them.
  torch::Tensor subcell_offset;
};

// What a warp samples, which depends on the pose only (1 x ... each; see Warped).
struct WarpSampling {
  torch::Tensor grid;            // 1 x OutRows x OutCols x 2: grid_sample's (u, v) per receiver cell
  torch::Tensor mask;            // 1 x 1 x OutRows x OutCols
  torch::Tensor subcell_offset;  // 1 x 2 x OutRows x OutCols
};
WarpSampling SamplingFor(const Se2& T_k_i, const perception::BevGrid& grid, const torch::TensorOptions& options);

// sender (N x C x OutRows x OutCols) at `grid` (N or 1 x h x w x 2, any crop of
// WarpSampling::grid), bilinear, border-clamped; not masked. Without autograd (inference) a
// hand-written sampler computes it (bev_warp.cc: ~2x faster), equal to grid_sample up to
// float rounding; with autograd, grid_sample (and its backward).
torch::Tensor SampleAt(const torch::Tensor& sender, const torch::Tensor& grid);

// sender: N x C x OutRows x OutCols. One pose for the whole batch.
Warped WarpToReceiver(const torch::Tensor& sender, const Se2& T_k_i, const perception::BevGrid& grid);

// Mean over senders that cover each cell: sum(m_i * mask_i) / sum(mask_i), 0 where no sender
// covers the cell (the zeros of masked cells are never counted). messages, masks: vectors of
// N x C x H x W and N x 1 x H x W; returns {mean, coverage = sum of masks}.
std::pair<torch::Tensor, torch::Tensor> MaskedMean(const std::vector<torch::Tensor>& messages,
                                                   const std::vector<torch::Tensor>& masks);

}  // namespace v2v::aggregation
