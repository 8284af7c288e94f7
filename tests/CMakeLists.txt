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
# The portable build's baseline (x86-64-v2, the loader's glibc-hwcaps choice masked off)
# computes the same bits as the build the CPU gets.
if(GRANSEG_PORTABLE AND GRANSEG_X86)
  add_test(NAME Portable.BaselineKernelsGiveTheSameBits
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/portable_same_bits.sh $<TARGET_FILE:granseg>)
endif()
# The Python module's tests (pytest), against the build tree's module and binary.
if(GRANSEG_PYTHON_BUILT)
  add_test(NAME Python.pytest COMMAND ${GRANSEG_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT
                       "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRANSEG_BINARY=$<TARGET_FILE:granseg>;OMP_WAIT_POLICY=passive")
endif()
# `cmake --install` into an empty prefix: the installed granseg runs and plots, Python
# imports the installed module, and a consumer project links granseg::granseg.
add_test(NAME Install.RunPlotImportAndLink COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${CMAKE_BINARY_DIR})
# One system over MPI ranks (mpirun -np 1..4) gives the bits of one process; skipped
# without mpirun.
add_test(NAME Mpi.SlabsGiveTheSameBits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_same_bits.sh $<TARGET_FILE:granseg>)
set_tests_properties(Mpi.SlabsGiveTheSameBits PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
