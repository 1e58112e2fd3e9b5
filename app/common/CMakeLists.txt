# Start-up code shared by the three programs (nothing from bmd_core or the GUI).
add_library(bmd_app_common STATIC huge_pages.cpp)
target_include_directories(bmd_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
