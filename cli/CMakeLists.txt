# cli: the `v2v` binary and its subcommands.
add_executable(v2v main.cc progress_bar.cc bench_output.cc sim_command.cc runtime_commands.cc fleet_run.cc setting_options.cc stress_command.cc bench_command.cc bench_transport.cc score_command.cc replay_command.cc train_command.cc eval_command.cc codec_commands.cc)
target_link_libraries(v2v PRIVATE v2v_codec_bench v2v_sim_bench v2v_sim v2v_sim_render v2v_sim_pcd v2v_node v2v_vehicle v2v_metrics_plot v2v_train v2v_fusion_study CLI11::CLI11 nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v)
set_target_properties(v2v PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Where `v2v fleet --secure` finds deploy/security/make_fleet_pki.sh.
target_compile_definitions(v2v PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
