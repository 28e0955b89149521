# poise_rt_core: the real-time executable's pieces — the YAML configuration
# (yaml-cpp from the cmeel-yaml-cpp wheel), the RT thread settings and clock,
# latency histograms, the lock-free log ring and its writer, the lifecycle
# loop and the session that assembles them (the executable: cpp/apps).
find_package(yaml-cpp 0.8 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_library(poise_rt_core STATIC
  rt_config.cpp
  latency_histogram.cpp
  log_ring.cpp
  realtime_thread.cpp
  rt_loop.cpp
  rt_session.cpp)
target_include_directories(poise_rt_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_rt_core PUBLIC poise_balance poise_bus Threads::Threads PRIVATE yaml-cpp::yaml-cpp)
target_compile_options(poise_rt_core PRIVATE -Wall -Wextra)
