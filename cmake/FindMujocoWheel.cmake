# FindMujocoWheel — MuJoCo from the `mujoco` PyPI wheel (no CMake config ships
# with it): an IMPORTED target over <site-packages>/mujoco/libmujoco.so.* and
# <site-packages>/mujoco/include.
#
#   find_package(MujocoWheel REQUIRED)   # needs Python_EXECUTABLE
#
# Result:
#   mujoco::mujoco          IMPORTED SHARED target
#   MujocoWheel_DIR_PACKAGE the wheel's package directory (holds libmujoco.so.*);
#                           use it as BUILD_RPATH for build-tree executables. An
#                           installed extension in site-packages/poise finds it
#                           through INSTALL_RPATH "$ORIGIN/../mujoco".
#   MujocoWheel_VERSION     e.g. 4.0.1 (from the library file name)
if(TARGET mujoco::mujoco)
  set(MujocoWheel_FOUND TRUE)
  return()
endif()

if(NOT Python_EXECUTABLE)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
endif()

execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
  OUTPUT_VARIABLE MujocoWheel_DIR_PACKAGE OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _mjw_rc ERROR_QUIET)

set(_mjw_lib "")
if(_mjw_rc EQUAL 0 AND EXISTS "${MujocoWheel_DIR_PACKAGE}")
  file(GLOB _mjw_libs "${MujocoWheel_DIR_PACKAGE}/libmujoco.so.*")
  list(SORT _mjw_libs)
  if(_mjw_libs)
    list(GET _mjw_libs -1 _mjw_lib)
  endif()
endif()

if(_mjw_lib AND EXISTS "${MujocoWheel_DIR_PACKAGE}/include/mujoco/mujoco.h")
  get_filename_component(_mjw_soname "${_mjw_lib}" NAME)   # the wheel's SONAME is the file name
  string(REGEX REPLACE "^libmujoco\\.so\\." "" MujocoWheel_VERSION "${_mjw_soname}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(MujocoWheel
  REQUIRED_VARS MujocoWheel_DIR_PACKAGE _mjw_lib
  VERSION_VAR MujocoWheel_VERSION
  FAIL_MESSAGE "poise: cannot locate the mujoco wheel (pip install mujoco==4.0.1) for ${Python_EXECUTABLE}")

if(MujocoWheel_FOUND)
  add_library(mujoco::mujoco SHARED IMPORTED GLOBAL)
  set_target_properties(mujoco::mujoco PROPERTIES
    IMPORTED_LOCATION "${_mjw_lib}"
    IMPORTED_SONAME "${_mjw_soname}"
    INTERFACE_INCLUDE_DIRECTORIES "${MujocoWheel_DIR_PACKAGE}/include")
  # visible from every directory (the target is GLOBAL; so is this path)
  set(MujocoWheel_DIR_PACKAGE "${MujocoWheel_DIR_PACKAGE}" CACHE INTERNAL "mujoco wheel package directory")
  message(STATUS "poise: mujoco ${MujocoWheel_VERSION} from ${MujocoWheel_DIR_PACKAGE}")
endif()
unset(_mjw_rc)
unset(_mjw_libs)
unset(_mjw_lib)
