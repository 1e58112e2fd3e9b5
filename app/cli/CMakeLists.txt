# `bmd`: the command-line tool (batch denoising, noise synthesis, metrics).
# One file per subcommand; common.cpp holds what they share.
add_executable(bmd
  main.cpp
  common.cpp
  cmd_denoise.cpp
  methods.cpp      # --method and every method's options, from the registry
  denoise_method.cpp  # denoise with a registry method other than the bilateral filter
  denoise_auto.cpp    # denoise --auto: the choice without a reference
  cmd_noise.cpp
  cmd_metrics.cpp
  cmd_info.cpp
  cmd_estimate.cpp
  cmd_sweep.cpp
  evaluate_loop.cpp  # the per-iteration evaluation shared by denoise and sweep
  region_args.cpp    # --region: which vertices denoise may move
  cmd_tile.cpp     # tiles with halos for a tiled denoise, and one tile's job
  cmd_merge.cpp    # the whole mesh from the tiles' results
)
target_link_libraries(bmd PRIVATE bmd_core bmd_app_common bmd_number_checks bmd::cli11 bmd::nlohmann_json)
target_compile_definitions(bmd PRIVATE BMD_VERSION="${BMD_VERSION}")
install(TARGETS bmd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
