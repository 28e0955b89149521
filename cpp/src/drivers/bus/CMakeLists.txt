# poise_bus: the ActuatorBus interface the real-time loop uses and its CAN
# (MIT-mode) and EtherCAT-style (CiA 402) implementations (the device side is
# in cpp/src/emulation). Standard library, POSIX sockets and the common types
# (Eigen) only.
add_library(poise_bus STATIC
  actuator_bus.cpp
  can_mit_bus.cpp
  ethercat_bus.cpp)
target_include_directories(poise_bus PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_bus PUBLIC poise_can poise_ethercat poise_udp Eigen3::Eigen)
target_compile_options(poise_bus PRIVATE -Wall -Wextra)
add_library(poise::bus ALIAS poise_bus)
