# poise_kinematics: pure geometry (Eigen only) — the parallel ankle, the support polygon.
add_library(poise_kinematics STATIC
  src/kinematics/parallel_ankle.cpp
  src/kinematics/convex_polygon.cpp)
target_include_directories(poise_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(poise_kinematics PUBLIC Eigen3::Eigen)
target_compile_options(poise_kinematics PRIVATE -Wall -Wextra)

# poise_dynamics: robot model and floating-base / centroidal dynamics over the
# precompiled libpinocchio_default algorithms. Pinocchio headers stay in these
# sources; public headers only forward-declare pinocchio types.
add_library(poise_dynamics STATIC
  src/model/robot_model.cpp
  src/dynamics/floating_base_dynamics.cpp
  src/dynamics/zmp.cpp)
target_include_directories(poise_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(poise_dynamics PUBLIC Eigen3::Eigen pinocchio::pinocchio_default pinocchio::pinocchio_parsers)
target_compile_options(poise_dynamics PRIVATE -Wall -Wextra)

# poise_wbc: the whole-body QP (the one TU that includes ProxQP's dense solver).
add_library(poise_wbc STATIC
  src/control/wbc/whole_body_qp.cpp)
target_include_directories(poise_wbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(poise_wbc PUBLIC poise_dynamics poise_gmc PRIVATE proxsuite::proxsuite)
target_compile_options(poise_wbc PRIVATE -Wall -Wextra ${POISE_QP_SIMD_OPTIONS})

# poise_balance: the composed 1 kHz tick (ankle FK → EKF → momentum
# coordination → WBC → actuator map). momentum_coordination.cpp holds the
# small stage-3 QP (its own ProxQP TU).
add_library(poise_balance STATIC
  src/control/balance/balance_controller.cpp
  src/control/balance/balance_indicators.cpp
  src/control/balance/push_recovery.cpp
  src/control/balance/standing_reference.cpp
  src/control/balance/recovery_step.cpp
  src/control/balance/foot_tilt_recovery.cpp
  src/control/balance/torso_attitude.cpp
  src/control/balance/posture_wave.cpp
  src/control/actuation/admittance_torque_tracking.cpp
  src/control/actuation/ankle_vibration_damping.cpp
  src/control/kinematic/embedded_motion_jacobian.cpp
  src/control/kinematic/embedded_motion_controller.cpp
  src/control/momentum/momentum_coordination.cpp)
target_include_directories(poise_balance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(poise_balance PUBLIC poise_wbc poise_kinematics poise_estimation poise_gmc poise_planning PRIVATE proxsuite::proxsuite)
target_compile_options(poise_balance PRIVATE -Wall -Wextra)
# Same SIMD options as poise_wbc: both TUs instantiate ProxQP's templates, and
# the linker keeps one copy of each, so they must be compiled alike.
set_source_files_properties(src/control/momentum/momentum_coordination.cpp PROPERTIES
  COMPILE_OPTIONS "${POISE_QP_SIMD_OPTIONS}")

add_library(poise_core INTERFACE)
target_link_libraries(poise_core INTERFACE poise_kinematics poise_dynamics poise_wbc)
add_library(poise::core ALIAS poise_core)

# Capabilities in their own folders, each with its own CMakeLists.txt
# (drivers: the shared UDP socket, CAN and EtherCAT-style buses; estimation: the
# EKF; planning: the LIPM footstep MPC; control/walking: the walking references;
# control/gmc: Global Motion Control on the global forcing space).
foreach(_dir src/drivers/udp src/drivers/can src/drivers/ethercat src/drivers/bus src/emulation src/estimation src/planning src/control/walking src/control/gmc src/config src/sim src/rt)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
add_subdirectory(apps)
