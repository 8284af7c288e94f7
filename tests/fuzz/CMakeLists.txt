# libFuzzer targets for granseg's parsers (built by run.sh with clang; not part of the
# main build). Only the sources the parsers need are compiled, with ASan + UBSan and
# libFuzzer's coverage instrumentation; toml++ is compiled in (header-only) so its
# parsing is instrumented too.
cmake_minimum_required(VERSION 3.25)
project(granseg_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

get_filename_component(GRANSEG_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
find_package(fmt REQUIRED)
find_path(TOMLPP_INCLUDE toml++/toml.h REQUIRED)

# -fno-sanitize=unreachable: Debian 12's toml++ 3.3 reaches a TOML_UNREACHABLE in
# is_non_ascii_horizontal_whitespace() on some non-ASCII input (upstream
# marzer/tomlplusplus#295, fixed by #305); that is the library's, not granseg's, and
# would stop every config fuzzing session within seconds. The input that shows it is
# kept in regressions/config/ (granseg itself reports a clean TOML syntax error).
set(SANITIZE -fsanitize=address,undefined -fno-sanitize=unreachable -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
add_library(granseg_fuzz_core STATIC
  ${GRANSEG_ROOT}/src/scenario/config_parse.cpp
  ${GRANSEG_ROOT}/src/scenario/config_keys.cpp
  ${GRANSEG_ROOT}/src/scenario/config_validate.cpp
  ${GRANSEG_ROOT}/src/scenario/config_value.cpp
  ${GRANSEG_ROOT}/src/scenario/toml_reader.cpp
  ${GRANSEG_ROOT}/src/scenario/run_plan.cpp
  ${GRANSEG_ROOT}/src/scenario/contact_law.cpp
  ${GRANSEG_ROOT}/src/scenario/base_shape.cpp
  ${GRANSEG_ROOT}/src/geometry/base_profile.cpp
  ${GRANSEG_ROOT}/src/io/xyz.cpp
  ${GRANSEG_ROOT}/src/io/atomic_file.cpp
  ${GRANSEG_ROOT}/src/io/checkpoint.cpp)
target_include_directories(granseg_fuzz_core PUBLIC ${GRANSEG_ROOT}/src ${TOMLPP_INCLUDE})
target_compile_definitions(granseg_fuzz_core PUBLIC TOML_HEADER_ONLY=1)
target_compile_options(granseg_fuzz_core PUBLIC ${SANITIZE} -fsanitize=fuzzer-no-link)
target_link_options(granseg_fuzz_core PUBLIC ${SANITIZE})
target_link_libraries(granseg_fuzz_core PUBLIC fmt::fmt)

foreach(target config xyz checkpoint checkpoint_payload)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE granseg_fuzz_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
