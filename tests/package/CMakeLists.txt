# The installed package, used from outside: install into a fresh prefix, build a consumer
# with find_package(v2v), receive + validate + decode a shipped message (install_and_consume.sh).
add_test(NAME PackageTest.ConsumerBuiltAgainstInstallDecodesShippedMessage
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(PackageTest.ConsumerBuiltAgainstInstallDecodesShippedMessage PROPERTIES TIMEOUT 600 LABELS integration)
