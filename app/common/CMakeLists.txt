# Start-up code shared by the three programs (nothing from bmd_core or the GUI):
# the heap on huge pages through mimalloc, except in sanitizer builds, which
# keep the sanitizer's allocator.
add_library(bmd_app_common STATIC huge_pages.cpp)
target_include_directories(bmd_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT BMD_SANITIZE)
  target_link_libraries(bmd_app_common PUBLIC bmd::mimalloc)
endif()
