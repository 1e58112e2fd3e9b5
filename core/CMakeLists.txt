# The bilateral filter (public header filter/bilateral.h; internal headers beside it).
set(BMD_FILTER_SOURCES
  filter/bilateral.cpp      # the public filter API: defaults, bilateral_denoise, BilateralFilter
  filter/step.cpp           # the fast step: batches of centres, lists or searches, kernels
  filter/kernels.cpp        # exp and the order-free sums, per instruction set
  filter/gather_avx512.cpp  # AVX-512 reading of the candidate lists
  filter/lists.cpp          # candidate lists of the connected neighbourhood
  filter/neighbourhood.cpp  # the ball neighbourhood's grid
  filter/normals.cpp        # the area-weighted vertex normal and its variants
  filter/estimate.cpp       # the paper's parameters from a pick
)
# The methods the paper compares itself with, and its successor (public header
# smoothing.h; internal
# helpers in smoothing/common.h).
set(BMD_SMOOTHING_SOURCES
  smoothing/common.cpp            # mesh-order adjacency, progress slices, shared checks
  smoothing/laplacian.cpp         # uniform Laplacian and Taubin lambda|mu
  smoothing/implicit_fairing.cpp  # Desbrun et al. 1999: backward Euler with Eigen's solvers
  smoothing/jones.cpp             # Jones, Durand, Desbrun 2003
  smoothing/normal_scheme.cpp     # the vertex update the normal filters share
  smoothing/normal_bilateral.cpp  # Zheng, Fu, Au, Tai 2011
  smoothing/guided_normal.cpp     # Zhang, Deng, Zhang, Bouaziz, Liu 2015
  smoothing/sun_normal.cpp        # Sun, Rosin, Martin, Langbein 2007
  smoothing/l0.cpp                # He and Schaefer 2013: L0 minimisation, Eigen's conjugate gradient
)
# The method registry (public header methods.h): one entry file per method.
set(BMD_METHOD_SOURCES
  methods/registry.cpp          # the list, settings, option strings
  methods/bilateral.cpp         # the paper's filter
  methods/laplacian.cpp         # uniform Laplacian and Taubin
  methods/implicit.cpp          # implicit fairing
  methods/jones.cpp             # Jones, Durand, Desbrun
  methods/normal_bilateral.cpp  # bilateral normal filtering
  methods/guided.cpp            # guided normal filtering
  methods/sun.cpp               # Sun et al.'s thresholded normal filtering
  methods/l0.cpp                # He and Schaefer's L0 minimisation
)
# Judging a result (public headers eval/evaluate.h, self_intersections.h,
# probe.h, iteration_record.h, stop_rule.h, ...; internal headers beside them).
set(BMD_EVAL_SOURCES
  eval/triangles.cpp          # faces as plain arrays
  eval/triangle_bvh.cpp       # Embree's BVH: closest points
  eval/box_pairs.cpp          # Embree's collision query: overlapping boxes
  eval/evaluator.cpp          # metrics against a reference
  eval/probe.cpp              # the noise probe
  eval/iteration_record.cpp   # per-iteration records as CSV and JSON
  eval/plot_svg.cpp           # ... and as an SVG chart
  eval/stop_rule.cpp          # when to stop stepping
  eval/reference_free.cpp     # the error estimate without a reference
  eval/sure.cpp               # ... and Stein's unbiased risk estimate
  eval/recorrupted.cpp        # ... and the recorrupted-to-recorrupted normals score
  eval/despike.cpp            # impulses set back onto the surface (the score's heavy-tailed copy)
  eval/auto_choose.cpp        # methods x grid x iterations ranked by the estimate
)
# The exact triangle-pair tests (CGAL) on the BVH's candidates, compiled apart:
# CGAL asks for -frounding-math, which the filter's code must not get.
add_library(bmd_core_exact OBJECT eval/self_intersections.cpp)
target_include_directories(bmd_core_exact PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(bmd_core_exact PRIVATE bmd::openmesh bmd::cgal bmd::embree bmd_tbb)
target_compile_features(bmd_core_exact PRIVATE cxx_std_20)
# Tiles with halos (public header tile.h; internal header tile/tile_files.h).
set(BMD_TILE_SOURCES
  tile/partition.cpp  # the spatial cut: median bisection into N cells
  tile/halo.cpp       # the halo the options need, and the proof that it sufficed
  tile/manifest.cpp   # manifest.json and the binary ids, faces and results
  tile/source.cpp     # what the cut reads: the mesh as arrays, without the Mesh
  tile/cut.cpp        # writing the tiles
  tile/run.cpp        # one tile's job
  tile/merge.cpp      # the whole mesh from the tiles' cores
)
# bmd_core: geometry, IO and the filter. Links OpenMesh, tinyobjloader and, for
# the evaluation, Embree, CGAL, TBB and (header-only, inside) nlohmann/json;
# nothing here knows about windows or GL.
add_library(bmd_core STATIC
  mesh.cpp
  topology.cpp
  parallel_items.cpp  # whole work items on TBB's pool, for the CLI
  atomic_file.cpp
  io/dispatch.cpp
  io/keep_obj.cpp
  io/mesh_build.cpp
  io/mesh_build_direct.cpp
  io/read_file.cpp
  io/read_obj.cpp
  io/obj_agreement.cpp  # tinyobjloader's reading against the scan (tests, fuzzer)
  io/read_off.cpp
  io/read_ply.cpp
  io/read_stl.cpp
  io/reverse_faces.cpp
  io/texture.cpp
  io/weld.cpp
  io/write_carried.cpp
  io/write_obj.cpp
  io/write_off.cpp
  io/write_ply.cpp
  io/write_stl.cpp
  io/write_soup.cpp
  ${BMD_FILTER_SOURCES}
  filter/reference.cpp  # the formula written out plainly: what the tests hold the filter to
  volume.cpp
  curvature.cpp
  closest_point.cpp  # nearest surface point by a linear scan (one pick)
  noise.cpp
  noise_level.cpp  # the noise level without a reference
  tangential_noise.cpp  # the jitter within the surface, which the noise level cannot see
  height_field.cpp # PCA frames and polynomial height fields of local patches
  region/region_file.cpp  # the region sidecar file
  region/weights.cpp      # selection, soft border, applying a step to a region
  ${BMD_SMOOTHING_SOURCES}
  ${BMD_METHOD_SOURCES}
  ${BMD_EVAL_SOURCES}
  ${BMD_TILE_SOURCES}
)
# In the tree: #include "core/filter/bilateral.h"; installed: #include <bmd/filter/bilateral.h>.
target_include_directories(bmd_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bmd_core
  PUBLIC bmd::openmesh
  PRIVATE bmd_core_exact bmd::tinyobjloader bmd::embree bmd_tbb Threads::Threads
  # Header-only and used only inside bmd_core's sources: at build time only,
  # so the exported bmd::core (a static library) carries no Eigen dependency.
  $<BUILD_INTERFACE:bmd::eigen>
  $<BUILD_INTERFACE:bmd::nlohmann_json>)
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
# No contraction into FMA: the scalar, AVX2 and AVX-512 kernels and list
# gathers must give the same bits. On every file of the fast path (kernels,
# gathers, the step that computes t^2 and h), as when it was one file.
set_source_files_properties(${BMD_FILTER_SOURCES} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")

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
# The public headers by module, installed as include/bmd/<module>/<name>.h
# beside the foundations (include/bmd/mesh.h, ...); they include each other by
# relative paths, which hold in the tree and installed alike.
set(BMD_PUBLIC_HEADERS
  errors.h progress.h mesh.h topology.h atomic_file.h volume.h curvature.h closest_point.h noise.h noise_level.h
  tangential_noise.h
  parallel_items.h)
set(BMD_PUBLIC_MODULE_HEADERS
  io/io.h io/attributes.h io/texture.h
  filter/bilateral.h filter/estimate.h
  smoothing/smoothing.h
  methods/methods.h
  region/region.h
  tile/tile.h
  eval/evaluate.h eval/self_intersections.h eval/probe.h eval/iteration_record.h eval/stop_rule.h
  eval/reference_free.h eval/auto_choose.h eval/sure.h eval/recorrupted.h eval/despike.h)
install(TARGETS bmd_core bmd_core_exact bmd_openmesh bmd_tinyobjloader bmd_embree bmd_cgal bmd_tbb EXPORT bmdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(FILES ${BMD_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bmd COMPONENT dev)
foreach(_h IN LISTS BMD_PUBLIC_MODULE_HEADERS)
  get_filename_component(_dir ${_h} DIRECTORY)
  install(FILES ${_h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bmd/${_dir} COMPONENT dev)
endforeach()
set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/bmd)
install(EXPORT bmdTargets NAMESPACE bmd:: DESTINATION ${_cmakedir} COMPONENT dev)
configure_package_config_file(bmdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/bmdConfig.cmake
  INSTALL_DESTINATION ${_cmakedir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bmdConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bmdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/bmdConfigVersion.cmake
  DESTINATION ${_cmakedir} COMPONENT dev)
