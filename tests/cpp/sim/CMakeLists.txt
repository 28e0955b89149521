# MujocoRobot is tested on pa45 itself: both MJCF variants are generated from
# the one Python description by the freshly built package (as control/ does
# for the URDF).
if(NOT TARGET poise_sim)
  return()
endif()
set(_pa45_closed_xml ${CMAKE_CURRENT_BINARY_DIR}/pa45_closed.xml)
set(_pa45_serial_xml ${CMAKE_CURRENT_BINARY_DIR}/pa45_serial.xml)
set(_pa45_deps _core ${PROJECT_SOURCE_DIR}/python/poise/robots/pa45_model.py ${PROJECT_SOURCE_DIR}/python/poise/robots/description.py)
foreach(_variant closed serial)
  add_custom_command(
    OUTPUT ${_pa45_${_variant}_xml}
    COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/python"
            ${Python_EXECUTABLE} -m poise.cli export-robot --mjcf ${_pa45_${_variant}_xml} --ankle ${_variant}
    DEPENDS ${_pa45_deps}
    COMMENT "Generating pa45_${_variant}.xml for the C++ sim tests")
endforeach()
add_custom_target(pa45_mjcf DEPENDS ${_pa45_closed_xml} ${_pa45_serial_xml})

poise_add_test(mujoco_robot_test mujoco_robot_test.cpp poise_sim)
add_dependencies(mujoco_robot_test pa45_mjcf)
target_compile_options(mujoco_robot_test PRIVATE -Wall -Wextra)
target_compile_definitions(mujoco_robot_test PRIVATE
  POISE_PA45_CLOSED_MJCF="${_pa45_closed_xml}" POISE_PA45_SERIAL_MJCF="${_pa45_serial_xml}")
# libmujoco.so.* lives in the wheel's package directory (next to the cmeel libs for Boost)
set_target_properties(mujoco_robot_test PROPERTIES
  BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib;${MujocoWheel_DIR_PACKAGE}")

# The composed controller in closed loop with the simulated pa45 (URDF and the
# ankle geometry also come from the Python description).
set(_pa45_urdf_sim ${CMAKE_CURRENT_BINARY_DIR}/pa45.urdf)
set(_pa45_ankles ${CMAKE_CURRENT_BINARY_DIR}/pa45_ankles.txt)
add_custom_command(
  OUTPUT ${_pa45_urdf_sim} ${_pa45_ankles}
  COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/python"
          ${Python_EXECUTABLE} -m poise.cli export-robot --urdf ${_pa45_urdf_sim} --ankle-geometry ${_pa45_ankles}
  DEPENDS ${_pa45_deps} ${PROJECT_SOURCE_DIR}/python/poise/cli.py
  COMMENT "Generating pa45.urdf and pa45_ankles.txt for the closed-loop test")
add_custom_target(pa45_control_files DEPENDS ${_pa45_urdf_sim} ${_pa45_ankles})
poise_add_test(closed_loop_test closed_loop_test.cpp poise_closed_loop)
add_dependencies(closed_loop_test pa45_mjcf pa45_control_files)
target_compile_definitions(closed_loop_test PRIVATE
  POISE_PA45_CLOSED_MJCF="${_pa45_closed_xml}" POISE_PA45_URDF="${_pa45_urdf_sim}" POISE_PA45_ANKLES="${_pa45_ankles}"
  POISE_QP_AVX2=$<BOOL:${POISE_QP_AVX2}>)
set_target_properties(closed_loop_test PROPERTIES BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib;${MujocoWheel_DIR_PACKAGE}")

# The virtual robot (MuJoCo behind the real bus protocols) against the real
# masters over UDP loopback, with fault injection.
find_package(Threads REQUIRED)
poise_add_test(virtual_robot_test virtual_robot_test.cpp poise_virtual_robot Threads::Threads)
add_dependencies(virtual_robot_test pa45_mjcf)
target_compile_options(virtual_robot_test PRIVATE -Wall -Wextra)
target_compile_definitions(virtual_robot_test PRIVATE POISE_PA45_CLOSED_MJCF="${_pa45_closed_xml}")
set_target_properties(virtual_robot_test PROPERTIES BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib;${MujocoWheel_DIR_PACKAGE}")
