# Fuzz targets for everything that parses bytes from the network or from files.
#   V2V_FUZZ=ON (clang): real libFuzzer binaries, run by deploy/fuzz.sh.
#   otherwise: the same targets with a standalone driver, run as a short ctest smoke.
set(V2V_FUZZ_TARGETS fuzz_container fuzz_rans fuzz_draco)
foreach(t ${V2V_FUZZ_TARGETS})
  if(V2V_FUZZ)
    add_executable(${t} ${t}.cc)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${t} ${t}.cc standalone_driver.cc)
    add_test(NAME ${t}_smoke COMMAND ${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} --mutations 5000)
    set_tests_properties(${t}_smoke PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  target_link_libraries(${t} PRIVATE v2v_compression)
  v2v_target_warnings(${t})
endforeach()

if(NOT V2V_FUZZ)
  add_executable(make_seed_corpus make_seed_corpus.cc)
  target_link_libraries(make_seed_corpus PRIVATE v2v_compression)
  v2v_target_warnings(make_seed_corpus)
endif()
