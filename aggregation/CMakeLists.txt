# aggregation: V2VNet's cross-vehicle fusion (libtorch). So far: the pairwise BEV warp,
# overlap masks and the mask-aware mean.
add_library(v2v_aggregation STATIC bev_warp.cc)
target_link_libraries(v2v_aggregation PUBLIC v2v_metrics ${TORCH_LIBRARIES})
target_include_directories(v2v_aggregation SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
v2v_target_warnings(v2v_aggregation)
