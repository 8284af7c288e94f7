cmake_minimum_required(VERSION 3.25)
project(granseg VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
include(GNUInstallDirs)

option(GRANSEG_TESTS "Build the test suite" ON)
option(GRANSEG_BENCH "Build Google Benchmark microbenchmarks" ON)
option(GRANSEG_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GRANSEG_PYTHON "Build the Python module (pybind11) when found" ON)
# A portable build runs on any x86-64 CPU of the last decade: the library is built for
# x86-64-v2, and again for v3 (AVX2) and v4 (AVX-512) into lib/glibc-hwcaps/LEVEL/, from
# which the dynamic loader picks the best build the CPU runs. Off: one build, for
# GRANSEG_ARCH.
option(GRANSEG_PORTABLE "Build the library for x86-64-v2, v3 and v4, chosen at load time" ON)

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)  # the compressed .vtp files
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# The HTTP server of `granseg view` (Debian's libcpp-httplib-dev).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(RANDOM123_INCLUDE Random123/philox.h REQUIRED)
# MPI is optional: `granseg sweep` spreads runs over ranks when it is there.
option(GRANSEG_MPI "Build granseg sweep with MPI support when MPI is found" ON)
if(GRANSEG_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# No fused multiply-adds the source does not write: the same bits on every -march.
add_compile_options(-ffp-contract=off)
# sqrt as one instruction with no errno check after it (nothing reads errno; the results
# are IEEE's either way), so that loops over pairs need no call or branch for it.
add_compile_options(-fno-math-errno)
# Floating-point exceptions are never read either, so a select may compute both of its
# sides: without AVX-512's masks GCC would not if-convert (and so not vectorise) loops
# whose selects add or subtract. The values are IEEE's either way.
add_compile_options(-fno-trapping-math)
add_compile_options(-g)
if(GRANSEG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The x86-64 level of the one build (GRANSEG_PORTABLE off) and of the static library the
# tests and benchmarks link: auto is the highest level the build machine runs, x86-64-v4
# (AVX-512: 32 vector registers, the force loop does 8 contacts per instruction), v3
# (AVX2: 4 contacts per instruction) or v2. The results are the same bits on every level.
set(GRANSEG_ARCH "auto" CACHE STRING "x86-64 level to build for (auto, x86-64-v2, x86-64-v3, x86-64-v4)")
set(GRANSEG_X86 OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(GRANSEG_X86 ON)
endif()
if(GRANSEG_ARCH STREQUAL "auto" AND GRANSEG_X86 AND NOT CMAKE_CROSSCOMPILING)
  try_run(granseg_level_ran granseg_level_built ${CMAKE_BINARY_DIR}/cpu-level
          ${CMAKE_SOURCE_DIR}/cmake/cpu_level.cpp RUN_OUTPUT_VARIABLE granseg_level)
  string(STRIP "${granseg_level}" granseg_level)
  if(NOT granseg_level_built OR NOT granseg_level_ran EQUAL 0 OR granseg_level STREQUAL "")
    set(granseg_level "x86-64-v2")
  endif()
  set(GRANSEG_NATIVE_LEVEL ${granseg_level})
else()
  set(GRANSEG_NATIVE_LEVEL ${GRANSEG_ARCH})
endif()
if(GRANSEG_PORTABLE AND GRANSEG_X86)
  set(GRANSEG_LEVELS x86-64-v2 x86-64-v3 x86-64-v4)
  list(APPEND GRANSEG_LEVELS ${GRANSEG_NATIVE_LEVEL})
  list(REMOVE_DUPLICATES GRANSEG_LEVELS)
  set(GRANSEG_BASE_LEVEL x86-64-v2)
else()
  set(GRANSEG_LEVELS ${GRANSEG_NATIVE_LEVEL})
  set(GRANSEG_BASE_LEVEL ${GRANSEG_NATIVE_LEVEL})
endif()
message(STATUS "granseg: library for ${GRANSEG_BASE_LEVEL}; levels built: ${GRANSEG_LEVELS}; "
               "tests and benchmarks: ${GRANSEG_NATIVE_LEVEL}")

# The commit, looked up at every build (cmake/git_version.cmake), into a generated header
# that only src/app/build_info.cpp includes.
set(GRANSEG_GIT_HEADER ${CMAKE_BINARY_DIR}/generated/granseg_git.hpp)
add_custom_target(granseg_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANSEG_GIT_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${GRANSEG_GIT_HEADER}
  COMMENT "" VERBATIM)

# What every build of the code needs to compile and link.
add_library(granseg_deps INTERFACE)
target_include_directories(granseg_deps INTERFACE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/include
                           ${RANDOM123_INCLUDE} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(granseg_deps INTERFACE GRANSEG_VERSION="${PROJECT_VERSION}"
                           GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(granseg_deps INTERFACE tomlplusplus::tomlplusplus CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX PkgConfig::CAIRO PkgConfig::HTTPLIB ZLIB::ZLIB ${CMAKE_DL_LIBS})
if(GRANSEG_MPI AND MPI_CXX_FOUND)
  target_link_libraries(granseg_deps INTERFACE MPI::MPI_CXX)
  target_compile_definitions(granseg_deps INTERFACE GRANSEG_HAVE_MPI)
endif()

# Every source under src/ but the executable's main, compiled once per level: position
# independent (for the shared library), symbols hidden but the public API's, calls inside
# the library not interposable.
file(GLOB_RECURSE GRANSEG_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM GRANSEG_SOURCES ${CMAKE_SOURCE_DIR}/src/granseg_main.cpp)
foreach(level IN LISTS GRANSEG_LEVELS)
  string(REPLACE "-" "_" tag ${level})
  add_library(granseg_objects_${tag} OBJECT ${GRANSEG_SOURCES})
  target_link_libraries(granseg_objects_${tag} PUBLIC granseg_deps)
  set_target_properties(granseg_objects_${tag} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(granseg_objects_${tag} PRIVATE -fno-semantic-interposition)
  if(GRANSEG_X86)
    target_compile_options(granseg_objects_${tag} PRIVATE -march=${level})
  endif()
  add_dependencies(granseg_objects_${tag} granseg_git_version)
endforeach()
string(REPLACE "-" "_" native_tag ${GRANSEG_NATIVE_LEVEL})
string(REPLACE "-" "_" base_tag ${GRANSEG_BASE_LEVEL})

# The tests and benchmarks link the build for this machine, statically.
add_library(granseg_core STATIC $<TARGET_OBJECTS:granseg_objects_${native_tag}>)
target_link_libraries(granseg_core PUBLIC granseg_deps)

# The library (libgranseg.so, target granseg::granseg): the base level in lib/, the
# others in lib/glibc-hwcaps/LEVEL/.
set(GRANSEG_LIB_DIR ${CMAKE_BINARY_DIR}/lib)
add_library(granseg_library SHARED $<TARGET_OBJECTS:granseg_objects_${base_tag}>)
add_library(granseg::granseg ALIAS granseg_library)
target_link_libraries(granseg_library PRIVATE granseg_deps)
target_include_directories(granseg_library INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(granseg_library PROPERTIES OUTPUT_NAME granseg EXPORT_NAME granseg
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                      LIBRARY_OUTPUT_DIRECTORY ${GRANSEG_LIB_DIR})
set(GRANSEG_HWCAPS_LIBS)
foreach(level IN LISTS GRANSEG_LEVELS)
  if(level STREQUAL GRANSEG_BASE_LEVEL OR NOT GRANSEG_PORTABLE)
    continue()
  endif()
  string(REPLACE "-" "_" tag ${level})
  add_library(granseg_library_${tag} SHARED $<TARGET_OBJECTS:granseg_objects_${tag}>)
  target_link_libraries(granseg_library_${tag} PRIVATE granseg_deps)
  set_target_properties(granseg_library_${tag} PROPERTIES OUTPUT_NAME granseg
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                        LIBRARY_OUTPUT_DIRECTORY ${GRANSEG_LIB_DIR}/glibc-hwcaps/${level})
  list(APPEND GRANSEG_HWCAPS_LIBS granseg_library_${tag})
endforeach()

# The command line: a main() over the library, which it finds beside itself.
add_executable(granseg src/granseg_main.cpp)
target_include_directories(granseg PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(granseg PRIVATE granseg_library)
set_target_properties(granseg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      BUILD_RPATH ${GRANSEG_LIB_DIR} INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
if(GRANSEG_HWCAPS_LIBS)
  add_dependencies(granseg ${GRANSEG_HWCAPS_LIBS})
endif()

if(GRANSEG_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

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
