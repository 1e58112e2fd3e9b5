# GUI tests of bmd-studio (label "gui"). They drive the real binary under an X
# server: CI wraps ctest in xvfb-run, so DISPLAY is expected to be set.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_executable(bmd-viewer-estimate estimate_helper.cpp)
target_link_libraries(bmd-viewer-estimate PRIVATE bmd_core)

# The GL-free parts (camera, picking, colour map, JSON) as plain unit tests,
# linked against the viewer's own library rather than recompiling its sources.
add_executable(test_viewer_units test_viewer_units.cpp)
target_link_libraries(test_viewer_units PRIVATE bmd_viewer_lib GTest::gtest_main)
gtest_discover_tests(test_viewer_units DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer)

# The document (meshes, history, parameters, pick) without a window: the
# load and step jobs run for real on the bundled mesh.
add_executable(test_document test_document.cpp)
target_compile_definitions(test_document PRIVATE BMD_TEST_MESH="${PROJECT_SOURCE_DIR}/assets/fandisk-noisy.obj"
  BMD_CLI="$<$<TARGET_EXISTS:bmd>:$<TARGET_FILE:bmd>>")
if(TARGET bmd)
  add_dependencies(test_document bmd)
endif()
target_link_libraries(test_document PRIVATE bmd_viewer_model GTest::gtest_main)  # no GL, no window
gtest_discover_tests(test_document DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer)

set(_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_mesh ${PROJECT_SOURCE_DIR}/assets/fandisk-noisy.obj)
set(_common --studio $<TARGET_FILE:bmd-studio> --mesh ${_mesh} --workdir ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME gui_screenshots
  COMMAND Python3::Interpreter ${_dir}/test_screenshots.py ${_common})
add_test(NAME gui_gestures
  COMMAND Python3::Interpreter ${_dir}/test_gestures.py ${_common}
          --estimate $<TARGET_FILE:bmd-viewer-estimate>
          "--bmd=$<$<TARGET_EXISTS:bmd>:$<TARGET_FILE:bmd>>")
add_test(NAME gui_dialogs
  COMMAND Python3::Interpreter ${_dir}/test_dialogs.py ${_common}
          "--bmd=$<$<TARGET_EXISTS:bmd>:$<TARGET_FILE:bmd>>")
add_test(NAME gui_judge
  COMMAND Python3::Interpreter ${_dir}/test_judge.py ${_common}
          "--bmd=$<$<TARGET_EXISTS:bmd>:$<TARGET_FILE:bmd>>"
          --pair ${PROJECT_SOURCE_DIR}/core/tests/data/benchmark/Fandisk0.3)
add_test(NAME gui_bad_file
  COMMAND Python3::Interpreter ${_dir}/test_bad_file.py ${_common})
add_test(NAME gui_no_reference
  COMMAND Python3::Interpreter ${_dir}/test_no_reference.py ${_common})
add_test(NAME gui_suggest_around
  COMMAND Python3::Interpreter ${_dir}/test_suggest_around.py ${_common}
          --bunny ${PROJECT_SOURCE_DIR}/core/tests/data/stanford-bunny.obj)
add_test(NAME gui_region
  COMMAND Python3::Interpreter ${_dir}/test_region.py ${_common}
          "--bmd=$<$<TARGET_EXISTS:bmd>:$<TARGET_FILE:bmd>>")
add_test(NAME gui_method_change
  COMMAND Python3::Interpreter ${_dir}/test_method_change.py ${_common})
add_test(NAME gui_crossings
  COMMAND Python3::Interpreter ${_dir}/test_crossings.py ${_common})
add_test(NAME gui_lasso
  COMMAND Python3::Interpreter ${_dir}/test_lasso.py ${_common})
add_test(NAME gui_pick_wheel
  COMMAND Python3::Interpreter ${_dir}/test_pick_wheel.py ${_common})
add_test(NAME gui_pick_scale
  COMMAND Python3::Interpreter ${_dir}/test_pick_scale.py ${_common})
add_test(NAME gui_orientation
  COMMAND Python3::Interpreter ${_dir}/test_orientation.py ${_common})
add_test(NAME gui_texture
  COMMAND Python3::Interpreter ${_dir}/test_texture.py ${_common})
set_tests_properties(gui_screenshots gui_gestures gui_dialogs gui_judge gui_bad_file gui_no_reference gui_suggest_around gui_region gui_method_change gui_crossings gui_lasso gui_pick_wheel gui_pick_scale gui_orientation gui_texture PROPERTIES LABELS gui TIMEOUT 300
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
# Refused before any window opens: no display needed, so not in the gui label.
add_test(NAME viewer_bad_options
  COMMAND Python3::Interpreter ${_dir}/test_bad_options.py ${_common})
set_tests_properties(viewer_bad_options PROPERTIES LABELS viewer TIMEOUT 120 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
# Visible windows all open at (0,0): two at once would steal each other's
# pointer and keyboard focus, so these never run in parallel with each other.
set_tests_properties(gui_gestures gui_dialogs gui_judge gui_bad_file gui_no_reference gui_suggest_around gui_region gui_method_change gui_crossings gui_lasso gui_pick_wheel gui_pick_scale gui_orientation PROPERTIES RESOURCE_LOCK bmd_studio_window)
