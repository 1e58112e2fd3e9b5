# `bmd`: the command-line tool (batch denoising, noise synthesis, metrics).
add_executable(bmd main.cpp)
target_link_libraries(bmd PRIVATE bmd_core bmd_app_common bmd::cli11)
target_compile_definitions(bmd PRIVATE BMD_VERSION="${BMD_VERSION}")
install(TARGETS bmd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
