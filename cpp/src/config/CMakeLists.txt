# poise_config: the one YAML file that poise_rt and the virtual robot both read
# (RtConfig: the robot, the controller, the bus, safety, the loop, walking and
# commands), its reader and writer over the configuration structs' field
# lists. Below both rt/ and sim/: yaml-cpp from the cmeel-yaml-cpp wheel.
find_package(yaml-cpp 0.8 REQUIRED CONFIG)
add_library(poise_config STATIC rt_config.cpp)
target_include_directories(poise_config PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_config PUBLIC poise_balance poise_walking poise_planning poise_bus poise_udp
  PRIVATE yaml-cpp::yaml-cpp)
target_compile_options(poise_config PRIVATE -Wall -Wextra)
