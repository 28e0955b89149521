# poise_rt: the real-time executable (its pieces are poise_rt_core, cpp/src/rt).
add_executable(poise_rt poise_rt.cpp)
target_link_libraries(poise_rt PRIVATE poise_rt_core)
target_compile_options(poise_rt PRIVATE -Wall -Wextra)
# Installed as poise/bin/poise_rt inside the package (the `poise_rt` console
# script execs it), next to the pin / yaml-cpp wheels' libraries.
set_target_properties(poise_rt PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python/poise/bin"
  BUILD_RPATH "${POISE_CMEEL_PREFIX}/lib"
  INSTALL_RPATH "$ORIGIN/../../cmeel.prefix/lib"
  INSTALL_RPATH_USE_LINK_PATH OFF)
install(TARGETS poise_rt RUNTIME DESTINATION poise/bin)
