# poise_can: classic CAN frames, the MIT-mode actuator protocol and the CAN
# transports (CAN over UDP, SocketCAN). Depends on nothing but the C++ standard
# library and POSIX/Linux sockets (drivers layer: uses only common).
add_library(poise_can STATIC
  can_transport.cpp
  mit_protocol.cpp
  sensor_frames.cpp
  can_udp_transport.cpp
  socketcan_transport.cpp)
target_include_directories(poise_can PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_can PUBLIC poise_udp)
target_compile_options(poise_can PRIVATE -Wall -Wextra)
add_library(poise::can ALIAS poise_can)
