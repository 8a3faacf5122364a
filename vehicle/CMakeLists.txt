# vehicle: the node's wiring — perception, codec and aggregation behind the runtime's
# SweepProcessor seam (simulator-free), V2V-Sim behind its SensorSource seam; sweep recordings on disk; the fleet's online scorer and the offline reference that
# the distributed path must reproduce.
add_library(v2v_vehicle STATIC vehicle_pipeline.cc sim_sensor_source.cc sweep_recording.cc recorded_run.cc fleet_scorer.cc fleet_results.cc offline_reference.cc vehicle_bench.cc
  experiment_config.cc node_settings.cc node_spec.cc fleet_spec.cc node_run.cc fleet_run.cc stress_sweep.cc recorded_score.cc)
target_link_libraries(v2v_vehicle PUBLIC v2v_node v2v_fusion_train PRIVATE v2v_sim_pcd v2v_sim_render v2v_metrics_plot v2v_mcap nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_vehicle)
