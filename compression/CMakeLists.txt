# compression: rANS entropy coder, bitstream container, raw / quant8+zstd feature codecs and
# the Draco LiDAR codec (no tensors); the learned hyperprior codec (libtorch) is its own library.
add_library(v2v_compression STATIC rans_coder.cc bitstream_container.cc feature_map.cc raw_codec.cc
  quant_zstd_codec.cc draco_lidar_codec.cc)
target_link_libraries(v2v_compression PUBLIC v2v_core PRIVATE zstd::libzstd_shared draco::draco)
v2v_target_warnings(v2v_compression)
