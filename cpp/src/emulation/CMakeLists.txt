# The device side of the buses, for the virtual robot, the loopback tests and
# the benchmarks: never linked into poise_rt.
# poise_can_emulation: an MIT-mode motor (decodes commands, encodes replies);
# drivers-layer dependencies only, so the sanitized fuzz build has it too.
add_library(poise_can_emulation STATIC mit_motor_emulator.cpp)
target_include_directories(poise_can_emulation PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_can_emulation PUBLIC poise_can)
target_compile_options(poise_can_emulation PRIVATE -Wall -Wextra)

if(TARGET poise_bus)
  # poise_emulation: whole robots behind each bus (the CAN motors and sensor
  # frames, the EtherCAT slave segment) and seeded link-fault injection (loss,
  # corruption at our protocol layer, duplication, delay): a CanTransport
  # decorator and an EtherCAT slave-segment frame hook.
  add_library(poise_emulation STATIC
    can_robot_emulator.cpp
    ethercat_robot_emulator.cpp
    link_faults.cpp
    faulty_can_transport.cpp
    ethercat_fault_hook.cpp)
  target_include_directories(poise_emulation PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
  target_link_libraries(poise_emulation PUBLIC poise_bus poise_can_emulation poise_ethercat poise_udp)
  target_compile_options(poise_emulation PRIVATE -Wall -Wextra)
endif()
