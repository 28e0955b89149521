# C++ unit tests (Boost.Test from the cmeel-boost wheel that pin pulls in).
find_package(Boost 1.80 REQUIRED COMPONENTS unit_test_framework)

# poise_add_test(<name> <source> <libs...>): one executable, one ctest entry.
function(poise_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} Boost::unit_test_framework)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})  # support/*.hpp
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK)
  set_target_properties(${name} PROPERTIES BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

poise_add_test(parallel_ankle_test kinematics/parallel_ankle_test.cpp poise_kinematics)
poise_add_test(floating_base_dynamics_test dynamics/floating_base_dynamics_test.cpp poise_dynamics)

foreach(_dir control drivers/udp drivers/can drivers/ethercat drivers/bus emulation estimation planning walking sim rt)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
