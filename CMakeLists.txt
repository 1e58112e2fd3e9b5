cmake_minimum_required(VERSION 3.25)
project(bmd_studio VERSION 0.2.0 LANGUAGES CXX)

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
# Off: the system allocator, so that heaptrack sees every allocation (it
# cannot follow mimalloc's) when the memory figures need attributing.
option(BMD_MIMALLOC "Link the programs with mimalloc" ON)

if(BMD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # The instrumentation makes GCC 12 see uninitialised reads inside OpenMesh's
  # inlined property code that the normal build does not report.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

add_compile_options(-Wall -Wextra)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/third_party)
include(openmesh)
include(tinyobjloader)
include(eigen)
include(cli11)
include(embree)
include(cgal)
include(tbb)
include(nlohmann_json)
if(BMD_MIMALLOC AND NOT BMD_SANITIZE)
  include(mimalloc)
endif()
find_package(Threads REQUIRED)

set(BMD_VERSION ${PROJECT_VERSION})

add_subdirectory(core)
add_subdirectory(app/common)
add_subdirectory(app/cli)
add_subdirectory(app/bench)
if(BMD_BUILD_VIEWER)
  include(glfw)
  include(imgui)
  include(glm)
  include(epoxy)
  include(stb)
  include(meshoptimizer)
  include(zlib)
  add_subdirectory(app/viewer)
endif()

if(BMD_BUILD_TESTS)
  enable_testing()
  include(gtest)
  add_subdirectory(core/tests)
  add_subdirectory(app/common/tests)
  if(BMD_BUILD_VIEWER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/viewer/tests/CMakeLists.txt)
    add_subdirectory(app/viewer/tests)
  endif()
endif()

# Packages: `cpack -G DEB` in the build directory gives bmd-studio_*.deb (the
# programs, desktop entry, icon, bundled meshes) and libbmd-dev_*.deb (bmd_core,
# its headers and CMake package). Run-time dependencies are computed by
# dpkg-shlibdeps; the -dev package needs the -dev packages its headers include.
set(CPACK_PACKAGE_NAME bmd-studio)
set(CPACK_PACKAGE_VENDOR "BMD Studio developers")
set(CPACK_PACKAGE_CONTACT "BMD Studio developers <bmd-studio@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Bilateral mesh denoising: viewer (bmd-studio) and command line (bmd)")
set(CPACK_PACKAGE_DESCRIPTION "Removes noise from triangle meshes (3D scans, CAD parts) with
Bilateral Mesh Denoising (Fleishman, Drori, Cohen-Or 2003). bmd-studio picks
the parameters interactively and steps the filter live; bmd does the same in
batch, synthesises noise and measures errors against a clean mesh.")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME bmd-studio)
# libepoxy opens libGL at run time, so dpkg-shlibdeps cannot see it; Mesa's
# drivers (llvmpipe included) draw where there is no GPU driver.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "libgl1, libgl1-mesa-dri")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libbmd-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# Embree, CGAL and TBB are linked into bmd_core privately; a static library
# hands them to whoever links it, so the -dev package needs theirs too.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libopenmesh-dev, libtinyobjloader-dev, libembree-dev, libcgal-dev, libtbb-dev")
set(CPACK_COMPONENT_DEV_DESCRIPTION "bmd_core: the bilateral mesh denoising library (static) with its CMake package")
include(CPack)
