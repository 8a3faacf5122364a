# sim: V2V-Sim — procedural city, traffic, rolling-shutter LiDAR, SDV selection, labels,
# dataset splits, noise hooks, statistics, PCD export and BEV pictures.
add_library(v2v_sim STATIC
  sim_config.cc vehicle_shape.cc lane_path.cc city.cc traffic.cc scene.cc lidar.cc
  sdv_selection.cc labels.cc noise.cc dataset.cc dataset_stats.cc)
target_link_libraries(v2v_sim PUBLIC v2v_core v2v_settings PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
v2v_target_warnings(v2v_sim)

# What `v2v bench sim` measures (ray casting a dense scene, indexing snippets).
add_library(v2v_sim_bench STATIC sim_bench.cc)
target_link_libraries(v2v_sim_bench PUBLIC v2v_sim nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_sim_bench)

# Output formats are their own libraries so that PCL and Cairo stay out of everything else.
add_library(v2v_sim_render STATIC bev_render.cc)
target_link_libraries(v2v_sim_render PUBLIC v2v_sim PRIVATE PkgConfig::CAIRO)
v2v_target_warnings(v2v_sim_render)

add_library(v2v_sim_pcd STATIC pcd_export.cc frame_export.cc)
target_link_libraries(v2v_sim_pcd PUBLIC v2v_sim v2v_settings PRIVATE ${PCL_LIBRARIES})
target_include_directories(v2v_sim_pcd SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
v2v_target_warnings(v2v_sim_pcd)
