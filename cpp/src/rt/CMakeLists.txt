# poise_rt_core: the real-time executable's pieces — its configuration
# (poise_config, cpp/src/config), the RT thread settings and clock,
# latency histograms, the lock-free log ring and its writer, the lifecycle
# loop, the walking planner (the MPC scheduler's thread and the UDP command
# channel) and the session that assembles them (the executable: cpp/apps).
find_package(yaml-cpp 0.8 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_library(poise_rt_core STATIC
  latency_histogram.cpp
  log_ring.cpp
  mpc_thread.cpp
  realtime_thread.cpp
  rt_loop.cpp
  rt_session.cpp
  walk_command_channel.cpp)
target_include_directories(poise_rt_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_rt_core PUBLIC poise_config Threads::Threads)
target_compile_options(poise_rt_core PRIVATE -Wall -Wextra)
