cmake_minimum_required(VERSION 3.25)
project(bmd_studio VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BMD_BUILD_VIEWER "Build the bmd-studio viewer (needs GL, GLFW, ImGui, GLM)" ON)
option(BMD_BUILD_TESTS "Build the test suite" ON)
option(BMD_SANITIZE "Build everything with AddressSanitizer + UBSan" OFF)
option(BMD_FUZZ "Build the libFuzzer targets in core/fuzz (Clang only)" OFF)

if(BMD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # The instrumentation makes GCC 12 see uninitialised reads inside OpenMesh's
  # inlined property code that the normal build does not report.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

add_compile_options(-Wall -Wextra)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/third_party)
include(openmesh)
include(tinyobjloader)
include(cli11)
find_package(Threads REQUIRED)

set(BMD_VERSION ${PROJECT_VERSION})

add_subdirectory(core)
add_subdirectory(app/cli)
add_subdirectory(app/bench)
if(BMD_BUILD_VIEWER)
  include(glfw)
  include(imgui)
  include(glm)
  include(epoxy)
  include(stb)
  add_subdirectory(app/viewer)
endif()

if(BMD_BUILD_TESTS)
  enable_testing()
  include(gtest)
  add_subdirectory(core/tests)
  if(BMD_BUILD_VIEWER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/viewer/tests/CMakeLists.txt)
    add_subdirectory(app/viewer/tests)
  endif()
endif()
