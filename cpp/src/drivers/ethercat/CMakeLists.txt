# poise_ethercat: EtherCAT-style bus over UDP — CiA 402 drive model (slave state
# machine + master helper), PDO mapping / process image, frame codec, master and
# emulated slave segment. Standard library + POSIX sockets only (drivers use common).
add_library(poise_ethercat STATIC
  cia402.cpp
  pdo_mapping.cpp
  ethercat_frame.cpp
  sensor_pdo.cpp
  ethercat_udp.cpp)
target_include_directories(poise_ethercat PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_ethercat PUBLIC poise_udp)
target_compile_options(poise_ethercat PRIVATE -Wall -Wextra)
add_library(poise::ethercat ALIAS poise_ethercat)
