# bmd_core: geometry, IO and the filter. Links OpenMesh and tinyobjloader only;
# nothing here knows about windows or GL.
add_library(bmd_core STATIC
  mesh.cpp
  topology.cpp
  atomic_file.cpp
  io/dispatch.cpp
  io/mesh_build.cpp
  io/read_file.cpp
  io/read_obj.cpp
  io/read_off.cpp
  io/read_ply.cpp
  io/read_stl.cpp
  io/write_obj.cpp
  io/write_off.cpp
  io/write_ply.cpp
  io/write_stl.cpp
  bilateral.cpp
  volume.cpp
  curvature.cpp
  estimate.cpp
  noise.cpp
  metrics.cpp
)
# In the tree: #include "core/bilateral.h"; installed: #include <bmd/bilateral.h>.
target_include_directories(bmd_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bmd_core
  PUBLIC bmd::openmesh
  PRIVATE bmd::tinyobjloader Threads::Threads)
target_compile_features(bmd_core PUBLIC cxx_std_20)
set_target_properties(bmd_core PROPERTIES EXPORT_NAME core)

# Enforce the layering: fail the configure step if someone links a GUI library.
get_target_property(_core_libs bmd_core LINK_LIBRARIES)
foreach(_lib IN LISTS _core_libs)
  if(_lib MATCHES "glfw|imgui|glm|epoxy|GL")
    message(FATAL_ERROR "bmd_core must not link ${_lib}: core knows nothing of windows")
  endif()
endforeach()

# The filter never reads floating-point exception flags; without this GCC will
# not turn the weight kernel's selects into vector blends (results unchanged).
# No contraction into FMA: the scalar, AVX2 and AVX-512 kernels must give the
# same bits.
set_source_files_properties(bilateral.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")

# Fuzz targets: coverage instrumentation for the library they exercise.
if(BMD_FUZZ)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_compile_options(bmd_core PRIVATE -fsanitize=fuzzer-no-link)
    add_subdirectory(fuzz)
  else()
    message(WARNING "BMD_FUZZ needs Clang (configure with -DCMAKE_CXX_COMPILER=clang++); fuzz targets skipped")
  endif()
endif()

# Installed: the static library, the public headers (not parallel.h, which is
# internal), and a CMake package: find_package(bmd CONFIG) -> bmd::core.
set(BMD_PUBLIC_HEADERS
  errors.h progress.h mesh.h topology.h io.h atomic_file.h bilateral.h volume.h curvature.h estimate.h noise.h metrics.h)
install(TARGETS bmd_core bmd_openmesh bmd_tinyobjloader EXPORT bmdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(FILES ${BMD_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bmd COMPONENT dev)
set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/bmd)
install(EXPORT bmdTargets NAMESPACE bmd:: DESTINATION ${_cmakedir} COMPONENT dev)
configure_package_config_file(bmdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/bmdConfig.cmake
  INSTALL_DESTINATION ${_cmakedir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bmdConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bmdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/bmdConfigVersion.cmake
  DESTINATION ${_cmakedir} COMPONENT dev)
