# aggregation: V2VNet's cross-vehicle fusion (libtorch) and the Output Fusion baseline.
add_library(v2v_output_fusion STATIC output_fusion.cc)
target_link_libraries(v2v_output_fusion PUBLIC v2v_metrics)
v2v_target_warnings(v2v_output_fusion)

add_library(v2v_aggregation STATIC bev_warp.cc v2vnet.cc fused_pnp.cc)
target_link_libraries(v2v_aggregation PUBLIC v2v_pnp_net ${TORCH_LIBRARIES})
target_include_directories(v2v_aggregation SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
v2v_target_warnings(v2v_aggregation)

# The one implementation of every fusion method (sender and receiver), used by the offline
# evaluation, the vehicle node and the offline reference; and the method registry.
add_library(v2v_fusion_method STATIC method.cc method_settings.cc vehicle_sweeps.cc fusion_method.cc)
target_link_libraries(v2v_fusion_method PUBLIC v2v_settings v2v_aggregation v2v_output_fusion v2v_compression v2v_learned_codec v2v_runtime)
v2v_target_warnings(v2v_fusion_method)

# Glue between sim/ and the fusion methods: multi-vehicle examples, training stages,
# offline evaluation of every method.
add_library(v2v_fusion_train STATIC train/fusion_example.cc train/v2vnet_trainer.cc train/fusion_eval.cc train/fusion_bench.cc train/train_stage.cc train/train_settings.cc train/eval_settings.cc)
target_link_libraries(v2v_fusion_train PUBLIC v2v_fusion_method v2v_aggregation v2v_output_fusion v2v_train v2v_compression v2v_learned_codec
                      PRIVATE nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_fusion_train)

# The paper's studies: plans of offline evaluations and their reports (tables, figures).
add_library(v2v_fusion_study STATIC train/fusion_study.cc)
target_link_libraries(v2v_fusion_study PUBLIC v2v_fusion_train PRIVATE v2v_metrics_plot nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_fusion_study)
