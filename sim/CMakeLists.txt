# sim: V2V-Sim — procedural city, traffic, rolling-shutter LiDAR, SDV selection, labels,
# dataset splits, noise hooks, PCD export and BEV pictures.
add_library(v2v_sim STATIC
  sim_config.cc vehicle_shape.cc lane_path.cc city.cc traffic.cc scene.cc lidar.cc
  sdv_selection.cc labels.cc noise.cc dataset.cc)
target_link_libraries(v2v_sim PUBLIC v2v_core PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
v2v_target_warnings(v2v_sim)
