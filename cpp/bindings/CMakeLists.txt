# poise._core — thin pybind11 module over the public C++ headers.
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  expose_kinematics.cpp
  expose_dynamics.cpp
  bench_kinematics.cpp
  bench_dynamics.cpp)
target_link_libraries(_core PRIVATE poise_core)
# In the build tree the module lands in <build>/python/poise so that
# PYTHONPATH=<build>/python:python imports it next to the sources.
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python/poise"
  # Installed next to the pin wheel's libraries, never the build-isolation prefix.
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib"
  INSTALL_RPATH_USE_LINK_PATH OFF)
install(TARGETS _core LIBRARY DESTINATION poise)
