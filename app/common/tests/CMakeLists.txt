# Tests of the programs' shared start-up code.
add_executable(huge_pages_probe huge_pages_probe.cpp)
target_link_libraries(huge_pages_probe PRIVATE bmd_app_common)

add_executable(test_huge_pages test_huge_pages.cpp)
target_link_libraries(test_huge_pages PRIVATE bmd_app_common GTest::gtest_main)
target_compile_definitions(test_huge_pages PRIVATE BMD_HUGE_PAGES_PROBE="$<TARGET_FILE:huge_pages_probe>")
add_dependencies(test_huge_pages huge_pages_probe)
gtest_discover_tests(test_huge_pages DISCOVERY_TIMEOUT 60 PROPERTIES LABELS app TIMEOUT 60)
