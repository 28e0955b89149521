# poise._bench — the C++ timing loops of bench/run.py, a module beside
# poise._core (which it imports: the loops take its types).
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_bench MODULE
  module.cpp
  bench_kinematics.cpp
  bench_dynamics.cpp
  bench_control.cpp
  bench_drivers.cpp
  bench_planning.cpp)
target_link_libraries(_bench PRIVATE poise_core poise_planning poise_emulation poise_closed_loop poise_gmc)
set_target_properties(_bench PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python/poise"
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco"
  INSTALL_RPATH_USE_LINK_PATH OFF)
install(TARGETS _bench LIBRARY DESTINATION poise)
