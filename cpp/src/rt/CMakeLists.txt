# poise_rt_core: the real-time executable's pieces — the YAML configuration
# (yaml-cpp from the cmeel-yaml-cpp wheel), the RT thread settings and clock,
# latency histograms, the lock-free log ring and its writer, the lifecycle
# loop, the walking planner (the MPC scheduler's thread and the UDP command
# channel) and the session that assembles them. poise_rt: the executable.
find_package(yaml-cpp 0.8 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_library(poise_rt_core STATIC
  rt_config.cpp
  latency_histogram.cpp
  log_ring.cpp
  mpc_thread.cpp
  realtime_thread.cpp
  rt_loop.cpp
  rt_session.cpp
  walk_command_channel.cpp)
target_include_directories(poise_rt_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_rt_core PUBLIC poise_balance poise_walking poise_planning poise_bus poise_udp Threads::Threads
  PRIVATE yaml-cpp::yaml-cpp)
target_compile_options(poise_rt_core PRIVATE -Wall -Wextra)

add_executable(poise_rt poise_rt_main.cpp)
target_link_libraries(poise_rt PRIVATE poise_rt_core)
target_compile_options(poise_rt PRIVATE -Wall -Wextra)
# Installed as poise/bin/poise_rt inside the package (the `poise_rt` console
# script execs it), next to the pin / yaml-cpp wheels' libraries.
set_target_properties(poise_rt PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python/poise/bin"
  BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib"
  INSTALL_RPATH "$ORIGIN/../../cmeel.prefix/lib"
  INSTALL_RPATH_USE_LINK_PATH OFF)
install(TARGETS poise_rt RUNTIME DESTINATION poise/bin)
