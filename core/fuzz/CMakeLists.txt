# libFuzzer targets, one per reader (PLY covers ASCII, binary and tristrips).
# Configured only with BMD_FUZZ=ON and Clang; see run-fuzzers.sh.
foreach(fmt obj ply off stl)
  add_executable(fuzz_${fmt} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${fmt} PRIVATE BMD_FUZZ_FORMAT="${fmt}")
  target_compile_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${fmt} PRIVATE bmd_core)
endforeach()
