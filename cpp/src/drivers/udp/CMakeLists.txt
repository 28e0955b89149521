# poise_udp: the IPv4 UDP socket setup shared by the CAN-over-UDP and the
# EtherCAT-over-UDP transports. Standard library + POSIX sockets only.
add_library(poise_udp STATIC udp_socket.cpp)
target_include_directories(poise_udp PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_compile_options(poise_udp PRIVATE -Wall -Wextra)
add_library(poise::udp ALIAS poise_udp)
