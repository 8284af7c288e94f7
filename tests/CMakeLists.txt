find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB GRANSEG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(granseg_tests ${GRANSEG_TEST_SOURCES})
target_link_libraries(granseg_tests PRIVATE granseg_core GTest::gtest_main)
target_compile_definitions(granseg_tests PRIVATE GRANSEG_BINARY="$<TARGET_FILE:granseg>")
add_dependencies(granseg_tests granseg)
# Passive waiting: with parallel test processes on 2 cores, spinning OpenMP threads starve each other.
gtest_discover_tests(granseg_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=passive)
# The arrows between the source folders (docs/ARCHITECTURE.md).
add_test(NAME Architecture.IncludesPointDown COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-layers.sh)
