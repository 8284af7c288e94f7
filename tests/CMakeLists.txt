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
# The Python module's tests (pytest), against the build tree's module and binary. Under the
# sanitizers the interpreter is not instrumented, so the sanitizer runtime is preloaded
# into it (it must come first in the process) and the module's code is checked too.
if(GRANSEG_PYTHON_BUILT)
  set(granseg_python_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRANSEG_BINARY=$<TARGET_FILE:granseg>;OMP_WAIT_POLICY=passive")
  if(GRANSEG_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE granseg_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE granseg_ubsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND granseg_python_env "LD_PRELOAD=${granseg_asan_runtime}:${granseg_ubsan_runtime}")
  endif()
  add_test(NAME Python.pytest COMMAND ${GRANSEG_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT "${granseg_python_env}")
endif()
# `cmake --install` into an empty prefix: the installed granseg runs and plots, Python
# imports the installed module, and a consumer project links granseg::granseg. What a user
# installs is the release build, so the sanitizer build does not install itself.
if(NOT GRANSEG_SANITIZE)
  add_test(NAME Install.RunPlotImportAndLink COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${CMAKE_BINARY_DIR})
  # `granseg view` in headless Chromium (tests/view): grains on the canvas, the scrubber, live
  # curves, the 3D page. Not in the sanitizer build: the server's code runs under the
  # sanitizers in the GoogleTests (test_view_server.cpp); Chromium and a run in an
  # instrumented binary would only add minutes.
  add_test(NAME View.Browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view/run_view_tests.sh $<TARGET_FILE:granseg>)
  set_tests_properties(View.Browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 ENVIRONMENT OMP_WAIT_POLICY=passive)
  # One system over MPI ranks (mpirun -np 1..4) gives the bits of one process; skipped
  # without mpirun. In the release suite only: OpenMPI is not instrumented, and four
  # oversubscribed ranks of a sanitizer build take minutes.
  add_test(NAME Mpi.SlabsGiveTheSameBits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_same_bits.sh $<TARGET_FILE:granseg>)
  set_tests_properties(Mpi.SlabsGiveTheSameBits PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
# The VTK files read by VTK itself (vtkmodules, from python3-paraview), and scripts/paraview_state.py rendering
# runs under pvbatch (paraview, python3-paraview, xvfb); each skips when its tool is absent.
# The rendering runs in the release suite only: it checks ParaView's picture, not granseg's
# code, which the file test already runs under the sanitizers.
set(granseg_vtk_tests vtk_files)
if(NOT GRANSEG_SANITIZE)
  list(APPEND granseg_vtk_tests paraview_state)
endif()
foreach(name IN LISTS granseg_vtk_tests)
  add_test(NAME Vtk.${name} COMMAND /usr/bin/python3 -m pytest -q -rs -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/vtk/test_${name}.py)
  set_tests_properties(Vtk.${name} PROPERTIES ENVIRONMENT "GRANSEG_BINARY=$<TARGET_FILE:granseg>;OMP_WAIT_POLICY=passive"
                       SKIP_REGULAR_EXPRESSION "[0-9]+ skipped in")
endforeach()
