cmake_minimum_required(VERSION 3.25)
project(granseg VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GRANSEG_TESTS "Build the test suite" ON)
option(GRANSEG_BENCH "Build Google Benchmark microbenchmarks" ON)
option(GRANSEG_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GRANSEG_NATIVE "Tune for the build machine (-march=native)" OFF)

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_path(RANDOM123_INCLUDE Random123/philox.h REQUIRED)
# MPI is optional: `granseg sweep` spreads runs over ranks when it is there.
option(GRANSEG_MPI "Build granseg sweep with MPI support when MPI is found" ON)
if(GRANSEG_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# auto: the highest level the build machine runs: x86-64-v4 (AVX-512: 32 vector registers,
# the force loop does 8 contacts per instruction), x86-64-v3 (AVX2: 4 contacts per
# instruction) or x86-64-v2 (every x86-64 CPU of the last 15 years). The results are the
# same bits on every level (-ffp-contract=off below). Set x86-64-v2 for a binary that must
# run on other, older machines.
set(GRANSEG_ARCH "auto" CACHE STRING "x86-64 level to build for (auto, x86-64-v2, x86-64-v3, ...)")
if(GRANSEG_ARCH STREQUAL "auto" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING)
  try_run(granseg_level_ran granseg_level_built ${CMAKE_BINARY_DIR}/cpu-level
          ${CMAKE_SOURCE_DIR}/cmake/cpu_level.cpp RUN_OUTPUT_VARIABLE granseg_level)
  string(STRIP "${granseg_level}" granseg_level)
  if(NOT granseg_level_built OR NOT granseg_level_ran EQUAL 0 OR granseg_level STREQUAL "")
    set(granseg_level "x86-64-v2")
  endif()
  message(STATUS "granseg: building for ${granseg_level} (GRANSEG_ARCH=auto)")
  set(GRANSEG_ARCH_FLAG ${granseg_level})
else()
  set(GRANSEG_ARCH_FLAG ${GRANSEG_ARCH})
endif()
if(GRANSEG_NATIVE)
  add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${GRANSEG_ARCH_FLAG})
endif()
# No fused multiply-adds the source does not write: the same bits on every -march.
add_compile_options(-ffp-contract=off)
# sqrt as one instruction with no errno check after it (nothing reads errno; the results
# are IEEE's either way), so that loops over pairs need no call or branch for it.
add_compile_options(-fno-math-errno)
# Floating-point exceptions are never read either, so a select may compute both of its
# sides: without AVX-512's masks GCC would not if-convert (and so not vectorise) loops
# whose selects add or subtract, the drift's among them (-fopt-info-vec, x86-64-v3).
# The values are IEEE's either way.
add_compile_options(-fno-trapping-math)
add_compile_options(-g)
if(GRANSEG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The commit, looked up at every build (cmake/git_version.cmake), into a generated header
# that only src/app/build_info.cpp includes.
set(GRANSEG_GIT_HEADER ${CMAKE_BINARY_DIR}/generated/granseg_git.hpp)
add_custom_target(granseg_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANSEG_GIT_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${GRANSEG_GIT_HEADER}
  COMMENT "" VERBATIM)

# Every source under src/ except the command-line entry point goes into one library,
# so tests and benchmarks link exactly the code the binary runs.
file(GLOB_RECURSE GRANSEG_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM GRANSEG_SOURCES ${CMAKE_SOURCE_DIR}/src/app/main.cpp)
add_library(granseg_core STATIC ${GRANSEG_SOURCES})
target_include_directories(granseg_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE})
target_include_directories(granseg_core PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(granseg_core granseg_git_version)
target_compile_definitions(granseg_core PUBLIC
  GRANSEG_VERSION="${PROJECT_VERSION}"
  GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(granseg_core PUBLIC tomlplusplus::tomlplusplus CLI11::CLI11 fmt::fmt
  OpenMP::OpenMP_CXX PkgConfig::CAIRO)
if(GRANSEG_MPI AND MPI_CXX_FOUND)
  target_link_libraries(granseg_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(granseg_core PUBLIC GRANSEG_HAVE_MPI)
endif()

add_executable(granseg src/app/main.cpp)
target_link_libraries(granseg PRIVATE granseg_core)
set_target_properties(granseg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(GRANSEG_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANSEG_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
