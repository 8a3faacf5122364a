# Fuzz targets for everything that parses bytes from the network or from files.
#   V2V_FUZZ=ON (clang): real libFuzzer binaries, run by deploy/fuzz.sh.
#   otherwise: the same targets with a standalone driver, run as a short ctest smoke.
# v2v_fuzz_target(name mutations libs...): the target, and without V2V_FUZZ its smoke test of
# `mutations` mutations of its committed corpus.
function(v2v_fuzz_target name mutations)
  if(V2V_FUZZ)
    add_executable(${name} ${name}.cc)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${name}.cc standalone_driver.cc)
    add_test(NAME ${name}_smoke COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} --mutations ${mutations})
    set_tests_properties(${name}_smoke PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN})
  v2v_target_warnings(${name})
endfunction()

foreach(t fuzz_container fuzz_rans fuzz_draco)
  v2v_fuzz_target(${t} 5000 v2v_compression)
endforeach()
v2v_fuzz_target(fuzz_mcap 5000 v2v_mcap)  # the MCAP reader (recordings on disk)
v2v_fuzz_target(fuzz_cdr 5000 v2v_cdr)  # the recorded DDS samples `v2v replay` decodes
# The learned codec's decoder (libtorch) with the shipped model.
v2v_fuzz_target(fuzz_learned 300 v2v_learned_codec)
target_compile_definitions(fuzz_learned PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT V2V_FUZZ)
  add_executable(make_seed_corpus make_seed_corpus.cc)
  target_link_libraries(make_seed_corpus PRIVATE v2v_compression v2v_mcap v2v_cdr)
  v2v_target_warnings(make_seed_corpus)
endif()
