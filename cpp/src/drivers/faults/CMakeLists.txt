# poise_faults: seeded link-fault injection (loss, corruption at our protocol
# layer, duplication, delay) for the virtual robot's bus ends: a CanTransport
# decorator and an EtherCAT slave-segment frame hook.
add_library(poise_faults STATIC
  link_faults.cpp
  faulty_can_transport.cpp
  ethercat_fault_hook.cpp)
target_include_directories(poise_faults PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_faults PUBLIC poise_can poise_ethercat poise_udp)
target_compile_options(poise_faults PRIVATE -Wall -Wextra)
