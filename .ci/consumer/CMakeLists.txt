# A stranger's project: links bmd_core from an installed prefix only.
#   cmake -S .ci/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B && B/consumer MESH
cmake_minimum_required(VERSION 3.25)
project(bmd_consumer LANGUAGES CXX)
find_package(bmd CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bmd::core)
