# poise_estimation: the floating-base EKF and the F/T contact detector.
# Eigen only — the caller provides leg kinematics (no Pinocchio dependency).
add_library(poise_estimation STATIC
  base_state_ekf.cpp
  contact_detector.cpp)
target_include_directories(poise_estimation PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(poise_estimation PUBLIC Eigen3::Eigen)
target_compile_options(poise_estimation PRIVATE -Wall -Wextra)
