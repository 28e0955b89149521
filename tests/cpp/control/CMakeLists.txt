# The WBC is tested on pa45 itself: its URDF is generated from the one Python
# description by the freshly built package (so C++ and Python see one robot).
set(_pa45_urdf ${CMAKE_CURRENT_BINARY_DIR}/pa45.urdf)
add_custom_command(
  OUTPUT ${_pa45_urdf}
  COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/python"
          ${Python_EXECUTABLE} -m poise.cli export-robot --urdf ${_pa45_urdf}
  DEPENDS _core ${PROJECT_SOURCE_DIR}/python/poise/robots/pa45_model.py ${PROJECT_SOURCE_DIR}/python/poise/robots/description.py
  COMMENT "Generating pa45.urdf for the C++ tests")
add_custom_target(pa45_urdf DEPENDS ${_pa45_urdf})

poise_add_test(whole_body_qp_test whole_body_qp_test.cpp poise_wbc)
add_dependencies(whole_body_qp_test pa45_urdf)
target_compile_definitions(whole_body_qp_test PRIVATE POISE_PA45_URDF="${_pa45_urdf}")

poise_add_test(proxqp_allocation_test proxqp_allocation_test.cpp poise_wbc proxsuite::proxsuite)

poise_add_test(balance_indicators_test balance_indicators_test.cpp poise_balance)

poise_add_test(momentum_coordination_test momentum_coordination_test.cpp poise_balance proxsuite::proxsuite)
add_dependencies(momentum_coordination_test pa45_urdf)
target_compile_definitions(momentum_coordination_test PRIVATE POISE_PA45_URDF="${_pa45_urdf}")

poise_add_test(torso_attitude_test torso_attitude_test.cpp poise_balance)

poise_add_test(push_recovery_test push_recovery_test.cpp poise_balance)
poise_add_test(admittance_torque_tracking_test admittance_torque_tracking_test.cpp poise_balance)
poise_add_test(ankle_vibration_damping_test ankle_vibration_damping_test.cpp poise_balance)

poise_add_test(embedded_motion_test embedded_motion_test.cpp poise_balance)
add_dependencies(embedded_motion_test pa45_urdf)
target_compile_definitions(embedded_motion_test PRIVATE POISE_PA45_URDF="${_pa45_urdf}")

poise_add_test(posture_wave_test posture_wave_test.cpp poise_balance)
add_dependencies(posture_wave_test pa45_urdf)
target_compile_definitions(posture_wave_test PRIVATE POISE_PA45_URDF="${_pa45_urdf}")

poise_add_test(gmc_test gmc_test.cpp poise_gmc)

poise_add_test(recovery_step_test recovery_step_test.cpp poise_balance)
