# perception: metrics (no tensors) first; the network, voxeliser and training follow.
add_library(v2v_metrics STATIC metrics.cc bev_grid.cc targets.cc)
target_link_libraries(v2v_metrics PUBLIC v2v_core PRIVATE nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_metrics)

add_library(v2v_metrics_plot STATIC pr_plot.cc)
target_link_libraries(v2v_metrics_plot PUBLIC v2v_metrics PRIVATE PkgConfig::CAIRO)
v2v_target_warnings(v2v_metrics_plot)
