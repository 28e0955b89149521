# poise._core — thin pybind11 module over the public C++ headers.
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  expose_kinematics.cpp
  expose_dynamics.cpp
  expose_control.cpp
  expose_estimation.cpp
  expose_sim.cpp
  expose_balance.cpp
  expose_planning.cpp
  expose_rt.cpp
  expose_virtual_robot.cpp
  expose_walking.cpp)
target_link_libraries(_core PRIVATE poise_core poise_estimation)
target_link_libraries(_core PRIVATE poise_closed_loop)
target_link_libraries(_core PRIVATE poise_planning)
target_link_libraries(_core PRIVATE poise_rt_core)  # load_rt_config
target_link_libraries(_core PRIVATE poise_virtual_robot)
# In the build tree the module lands in <build>/python/poise so that
# PYTHONPATH=<build>/python:python imports it next to the sources.
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python/poise"
  # Installed next to the pin and mujoco wheels' libraries, never the build-isolation prefix.
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco"
  INSTALL_RPATH_USE_LINK_PATH OFF)
install(TARGETS _core LIBRARY DESTINATION poise)
