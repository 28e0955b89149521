# poise_gmc: Global Motion Control on the global forcing space ("Global Motion Control and Support Base
# Planning", §II-B–E, §III-C, §III-D) over the support base (poise_kinematics' ConvexPolygon): the ZMP of a global
# forcing, the GMC PD law, the global state helpers (ω = I⁻¹L, angular excursion, principal angles), the
# control potentials and their minimisation, the analytic jerk-level solution, and ground-phase support-base planning
# (§IV-A: where and when the swing foot lands). Eigen only.
add_library(poise_gmc STATIC
  global_state.cpp
  gmc_pd_law.cpp
  gmc_potential.cpp
  jerk_solution.cpp
  jerk_level_solver.cpp
  global_motion_control.cpp
  support_base_planner.cpp)
target_include_directories(poise_gmc PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_gmc PUBLIC poise_kinematics)
target_compile_options(poise_gmc PRIVATE -Wall -Wextra)
