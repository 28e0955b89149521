# poise_sim: MuJoCo stepped from C++ (the simulated robot behind SensorFrame /
# ActuatorCommand). MuJoCo comes from the `mujoco` PyPI wheel through
# cmake/FindMujocoWheel.cmake (IMPORTED target mujoco::mujoco).
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(MujocoWheel REQUIRED)

add_library(poise_sim STATIC mujoco_robot.cpp fall_detection.cpp)
target_include_directories(poise_sim PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_sim PUBLIC Eigen3::Eigen mujoco::mujoco)
target_compile_options(poise_sim PRIVATE -Wall -Wextra)
add_library(poise::sim ALIAS poise_sim)

# The balance controller in closed loop with the simulated robot (C++ only per tick).
add_library(poise_closed_loop STATIC closed_loop.cpp)
target_link_libraries(poise_closed_loop PUBLIC poise_sim poise_balance poise_walking)
target_compile_options(poise_closed_loop PRIVATE -Wall -Wextra)

# The MuJoCo robot behind the real bus protocols (CAN MIT over CAN-over-UDP,
# EtherCAT-style over UDP) with fault injection, configured by the same
# RtConfig as poise_rt (poise_config).
add_library(poise_virtual_robot STATIC virtual_robot.cpp)
target_link_libraries(poise_virtual_robot PUBLIC poise_sim poise_emulation poise_config)
target_compile_options(poise_virtual_robot PRIVATE -Wall -Wextra)
