# poise_planning: the LIPM footstep MPC and the 1 kHz walking pieces between
# its updates (swing trajectory, gait scheduler). lipm_mpc.cpp is a ProxQP translation
# unit: it gets the same SIMD options as the other two (poise_wbc and
# momentum_coordination.cpp), since the linker keeps one copy of each ProxQP
# template instantiation. No Pinocchio here (planning uses common + the QP
# only, and the gait scheduler estimation's Eigen-only F/T contact detector).
add_library(poise_planning STATIC
  lipm_mpc.cpp
  swing_trajectory.cpp
  gait_scheduler.cpp
  walk_command.cpp)
target_include_directories(poise_planning PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_planning PUBLIC Eigen3::Eigen poise_estimation PRIVATE proxsuite::proxsuite)
target_compile_options(poise_planning PRIVATE -Wall -Wextra ${POISE_QP_SIMD_OPTIONS})
