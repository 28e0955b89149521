# poise_walking: the walking references of the 1 kHz tick (the plan mailbox
# from the MPC scheduler, the gait scheduler's contacts/ramps/swing feet, the
# plan's CoM) behind the BalanceController's ReferenceSource hook. No
# Pinocchio and no ProxQP in these TUs (the MPC solve is the scheduler's),
# and the MPC scheduler (simulation and poise_rt run the same one).
add_library(poise_walking STATIC
  mpc_scheduler.cpp
  plan_mailbox.cpp
  support_base_stepping.cpp
  walking_reference.cpp
  zmp_model_feedforward.cpp)
target_include_directories(poise_walking PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
# poise_wbc: WbcReferences (whole_body_qp.hpp, whose model header names Pinocchio types)
# poise_balance: the sole geometry's helpers (balance_indicators); poise_gmc: support-base planning
target_link_libraries(poise_walking PUBLIC Eigen3::Eigen poise_planning poise_wbc poise_gmc poise_balance)
target_compile_options(poise_walking PRIVATE -Wall -Wextra)
