# Unit tests of bmd_core and the bmd CLI; they mirror the sources.
add_library(bmd_test_fixtures STATIC fixtures.cpp)
target_link_libraries(bmd_test_fixtures PUBLIC bmd_core)
# Private: only fixtures.cpp spells the paths (data_path, asset_path). As
# public definitions these absolute paths entered every test's compile line,
# so no test object could be reused from a compiler cache filled elsewhere.
target_compile_definitions(bmd_test_fixtures PRIVATE
  BMD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  BMD_ASSETS="${PROJECT_SOURCE_DIR}/assets")

set(BMD_CORE_TESTS
  test_mesh
  test_topology
  test_mesh_build
  test_io
  test_attributes
  test_region
  test_read_file
  test_read_obj
  test_read_off
  test_read_ply
  test_read_stl
  test_write_comment
  test_write_soup
  test_reverse_faces
  test_texture
  test_errors
  test_atomic_file
  test_bilateral
  test_reference
  test_kernels
  test_volume
  test_curvature
  test_estimate
  test_closest_point
  test_noise
  test_noise_level
  test_tangential_noise
  test_height_field
  test_metrics
  test_regressions
  test_hardening
  test_eval_evaluator
  test_eval_angle
  test_eval_self_intersections
  test_eval_triangles
  test_eval_box_pairs
  test_eval_probe
  test_eval_stop_rule
  test_eval_record
  test_tile
  test_methods
  test_reference_free
  test_sure
  test_recorrupted
  test_despike
  test_guided_normal
  test_sun_normal
  test_l0
  test_auto_choose
)
foreach(t IN LISTS BMD_CORE_TESTS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE bmd_test_fixtures GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
endforeach()

# The self-intersection count is checked against CGAL's triangle test on
# every pair (a brute force independent of the clusters and filters).
target_link_libraries(test_eval_self_intersections PRIVATE bmd::cgal)

# The height fields are an internal header of the core's, in Eigen's terms.
target_link_libraries(test_height_field PRIVATE bmd::eigen)

# The JSON report is read back with the library that wrote it.
target_link_libraries(test_eval_record PRIVATE bmd::nlohmann_json)

# The CLI tests run the real `bmd` binary.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli PRIVATE BMD_CLI="$<TARGET_FILE:bmd>" BMD_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(test_cli bmd)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

# The CLI and files: signals during a save, --overwrite, notes, FIFOs.
add_executable(test_cli_files test_cli_files.cpp)
target_link_libraries(test_cli_files PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli_files PRIVATE BMD_CLI="$<TARGET_FILE:bmd>")
add_dependencies(test_cli_files bmd)
gtest_discover_tests(test_cli_files DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
add_executable(test_cli_region test_cli_region.cpp)
target_link_libraries(test_cli_region PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli_region PRIVATE BMD_CLI="$<TARGET_FILE:bmd>")
add_dependencies(test_cli_region bmd)
gtest_discover_tests(test_cli_region DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

add_executable(test_cli_eval test_cli_eval.cpp)
target_link_libraries(test_cli_eval PRIVATE bmd_test_fixtures GTest::gtest_main bmd::nlohmann_json)
target_compile_definitions(test_cli_eval PRIVATE BMD_CLI="$<TARGET_FILE:bmd>")
add_dependencies(test_cli_eval bmd)
gtest_discover_tests(test_cli_eval DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

# Long runs (1,000 filter iterations), seconds in the normal suite; `ctest -L long`.
add_executable(test_long test_long.cpp)
target_link_libraries(test_long PRIVATE bmd_test_fixtures GTest::gtest_main)
gtest_discover_tests(test_long DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)

# The comparison methods (core/smoothing.h).
foreach(t IN ITEMS test_laplacian test_implicit_fairing test_jones test_normal_bilateral)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE bmd_test_fixtures GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
endforeach()

# `bmd denoise --method ...` through the real binary.
add_executable(test_cli_methods test_cli_methods.cpp)
target_link_libraries(test_cli_methods PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli_methods PRIVATE BMD_CLI="$<TARGET_FILE:bmd>")
add_dependencies(test_cli_methods bmd)
gtest_discover_tests(test_cli_methods DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

# `bmd tile` / `bmd merge` through the real binary; the long variant runs them
# at the size tiling is for: the ~557K-vertex bunny in 8 tiles through GNU parallel,
# bit-identical to the whole-mesh run (`ctest -L long`).
add_executable(test_cli_tile test_cli_tile.cpp)
target_link_libraries(test_cli_tile PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli_tile PRIVATE BMD_CLI="$<TARGET_FILE:bmd>")
add_dependencies(test_cli_tile bmd)
gtest_discover_tests(test_cli_tile DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
add_executable(test_cli_tile_long test_cli_tile.cpp)
target_link_libraries(test_cli_tile_long PRIVATE bmd_test_fixtures GTest::gtest_main)
target_compile_definitions(test_cli_tile_long PRIVATE BMD_CLI="$<TARGET_FILE:bmd>" BMD_TILE_LONG=1)
add_dependencies(test_cli_tile_long bmd)
gtest_discover_tests(test_cli_tile_long DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long TIMEOUT 900)
