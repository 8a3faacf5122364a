# mcap: the MCAP container (mcap.dev/spec), written and read against the specification — Debian
# packages no MCAP C++ library (mcap_format.h). zstd chunks, zlib's CRC-32 (the one MCAP uses).
add_library(v2v_mcap STATIC mcap_writer.cc mcap_reader.cc)
target_link_libraries(v2v_mcap PUBLIC v2v_core PRIVATE zstd::libzstd_shared ZLIB::ZLIB)
v2v_target_warnings(v2v_mcap)
