# perception: metrics (no tensors) first; the network, voxeliser and training follow.
add_library(v2v_metrics STATIC metrics.cc bev_grid.cc grid_config.cc targets.cc own_footprint.cc paired_bootstrap.cc)
target_link_libraries(v2v_metrics PUBLIC v2v_core PRIVATE v2v_settings nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_metrics)

add_library(v2v_metrics_plot STATIC pr_plot.cc rate_plot.cc rate_plot_inputs.cc line_plot.cc)
target_link_libraries(v2v_metrics_plot PUBLIC v2v_metrics PRIVATE PkgConfig::CAIRO nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_metrics_plot)

# The network (libtorch). Only this library and its users compile torch headers.
add_library(v2v_pnp_net STATIC pnp_net.cc sparse_conv.cc int8_head.cc)
target_link_libraries(v2v_pnp_net PUBLIC v2v_metrics ${TORCH_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(v2v_pnp_net SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
v2v_target_warnings(v2v_pnp_net)

# Training and No-Fusion evaluation on V2V-Sim (glue between sim/ and perception/).
add_library(v2v_train STATIC train/sample_builder.cc train/batch_loader.cc train/checkpoint.cc train/trainer.cc train/codec_trainer.cc train/feature_maps.cc train/perception_bench.cc train/weight_average.cc train/nofusion_report.cc train/training_loop.cc train/codec_bench_run.cc)
target_link_libraries(v2v_train PUBLIC v2v_pnp_net v2v_sim v2v_learned_codec PRIVATE v2v_codec_bench nlohmann_json::nlohmann_json Threads::Threads)
v2v_target_warnings(v2v_train)
