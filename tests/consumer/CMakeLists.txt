# A program of a granseg user: found with find_package, linked against granseg::granseg.
cmake_minimum_required(VERSION 3.25)
project(granseg_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(granseg 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE granseg::granseg)
