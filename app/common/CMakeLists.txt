# Start-up code shared by the three programs (nothing from the GUI), and the
# shell quoting of printed commands: the heap
# on huge pages through mimalloc, except in sanitizer builds, which keep the
# sanitizer's allocator; and the termination-signal handler that removes
# unfinished temporary files (signals.h, whose inline part names bmd_core's
# AtomicFile; signals.cpp itself needs nothing from bmd_core).
add_library(bmd_app_common STATIC huge_pages.cpp heap_trim.cpp signals.cpp shell_quote.cpp)
target_include_directories(bmd_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                          PRIVATE ${PROJECT_SOURCE_DIR})  # "core/atomic_file.h"
if(TARGET bmd::mimalloc)
  target_link_libraries(bmd_app_common PUBLIC bmd::mimalloc)
endif()

# The number checks of both programs' command lines (CLI11 validators), apart
# from the start-up code so that the bench does not link CLI11 for nothing.
add_library(bmd_number_checks STATIC number_checks.cpp)
target_include_directories(bmd_number_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bmd_number_checks PUBLIC bmd::cli11)
