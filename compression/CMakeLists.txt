# compression: rANS entropy coder, bitstream container, raw / quant8+zstd feature codecs and
# the Draco LiDAR codec (no tensors); the learned hyperprior codec (libtorch) is its own library.
add_library(v2v_compression STATIC rans_coder.cc bitstream_container.cc feature_map.cc raw_codec.cc
  quant_zstd_codec.cc draco_lidar_codec.cc)
target_link_libraries(v2v_compression PUBLIC v2v_core PRIVATE zstd::libzstd_shared draco::draco)
target_sources(v2v_compression PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
  bitstream_container.h feature_codec.h rans_coder.h draco_lidar_codec.h)
v2v_target_warnings(v2v_compression)

# What `v2v bench codec` measures (codec sizes and times, rANS, Draco), on frames the caller brings.
add_library(v2v_codec_bench STATIC codec_bench.cc)
target_link_libraries(v2v_codec_bench PUBLIC v2v_compression nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_codec_bench)

# Deterministic hyper-synthesis: torch-free, fixed summation order, no FMA contraction.
add_library(v2v_hyper_synthesis STATIC learned/hyper_synthesis.cc)
target_link_libraries(v2v_hyper_synthesis PUBLIC v2v_core)
target_sources(v2v_hyper_synthesis PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
  learned/hyper_synthesis.h learned/scale_table.h)
set_source_files_properties(learned/hyper_synthesis.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
v2v_target_warnings(v2v_hyper_synthesis)

# The learned hyperprior codec (libtorch). Its public header (learned_codec.h) is torch-free.
add_library(v2v_learned_codec STATIC learned/hyperprior_net.cc learned/codec_export.cc learned/learned_codec.cc learned/bitstream_inspect.cc)
target_link_libraries(v2v_learned_codec PUBLIC v2v_compression v2v_hyper_synthesis ${TORCH_LIBRARIES})
target_include_directories(v2v_learned_codec SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_sources(v2v_learned_codec PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES learned/learned_codec.h)
v2v_target_warnings(v2v_learned_codec)
