# bmd-bench: speed figures of the filter, IO and curvature (built by default,
# never run by the test suite).
add_executable(bmd-bench main.cpp)
target_link_libraries(bmd-bench PRIVATE bmd_core bmd_app_common bmd::tinyobjloader Threads::Threads)
target_compile_definitions(bmd-bench PRIVATE BMD_BENCH_DATA="${PROJECT_SOURCE_DIR}/core/tests/data")
