# poise — real-time balance and walking control for humanoids with a parallel ankle.
# One CMake project builds: the C++ core (poise_core), the Python extension
# (poise._core) and, with POISE_BUILD_TESTS=ON, the ctest suite.
cmake_minimum_required(VERSION 3.22)
project(poise VERSION 0.1.0 LANGUAGES CXX)
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW)  # Boost from its own BoostConfig.cmake (cmeel-boost)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# -O3, but never -march=native / -mavx in code that includes Pinocchio (the
# prebuilt wheels are built without AVX; mismatched Eigen alignment segfaults).
# The ProxQP translation units include no Pinocchio header: see POISE_QP_AVX2.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# AVX2 + FMA for the two translation units that hold ProxQP (the whole-body QP
# and momentum coordination's stage-3 QP): −22 % instructions in the WBC
# solve, but no change in bench/run.py controller.tick beyond the VM's
# noise. Their Eigen code
# is kept ABI-identical to the SSE-only rest (and to the Pinocchio wheels):
# 16-byte alignment for fixed-size members and heap blocks
# (EIGEN_MAX_ALIGN_BYTES=16, plain malloc), so objects cross between the TUs
# unchanged. With 32-byte packets on 16-byte-aligned heap blocks, the
# vectorised loops' rounding then depends on where malloc put each block:
# identical controllers fed the same frames differ by about 1e-14 N·m per
# tick, and a walk amplifies that. So the option is OFF by
# default, which makes every run bit-for-bit reproducible. Turn it ON only on a
# host with AVX2 + FMA.
include(CheckCXXSourceRuns)
check_cxx_source_runs([=[
int main() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? 0 : 1; }
]=] POISE_HOST_HAS_AVX2_FMA)
option(POISE_QP_AVX2 "Compile the ProxQP translation units with AVX2 + FMA (runs then not bit-reproducible)" OFF)
if(POISE_QP_AVX2 AND NOT POISE_HOST_HAS_AVX2_FMA)
  message(FATAL_ERROR "POISE_QP_AVX2=ON: this host does not run AVX2 + FMA")
endif()
set(POISE_QP_SIMD_OPTIONS "")
if(POISE_QP_AVX2)
  # (-Wno-array-bounds: gcc 12 flags Eigen's 4-wide path on 3-vectors, which never runs.)
  set(POISE_QP_SIMD_OPTIONS -mavx2 -mfma -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1 -Wno-array-bounds)
endif()
message(STATUS "poise: ProxQP translation units with AVX2+FMA: ${POISE_QP_AVX2}")

option(POISE_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(POISE_BUILD_PYTHON "Build the Python extension poise._core" ON)
option(POISE_SANITIZE_DRIVERS
       "Build ONLY the drivers libraries (udp, can, ethercat) and the decoder fuzz harnesses, under ASan + UBSan (no Pinocchio, no Python)"
       OFF)

# A small, fast build for CI (tools/test.sh): the protocol decoders under the
# sanitizers, fuzzed by tests/fuzz. It needs nothing but the compiler.
if(POISE_SANITIZE_DRIVERS)
  set(CMAKE_CXX_FLAGS_RELEASE "-O1")  # quick to compile; asserts stay on
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  foreach(_dir udp can ethercat)
    add_subdirectory(cpp/src/drivers/${_dir})
  endforeach()
  add_subdirectory(cpp/src/emulation)  # poise_can_emulation only (no poise_bus here)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()

# --- dependencies from PyPI wheels (cmeel prefix inside site-packages) -------
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), 'cmeel.prefix'))"
  OUTPUT_VARIABLE POISE_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _cmeel_rc)
if(NOT _cmeel_rc EQUAL 0 OR NOT EXISTS "${POISE_CMEEL_PREFIX}")
  message(FATAL_ERROR "poise: cannot locate the cmeel prefix (pip install pin==4.1.0 proxsuite==0.8.0 cmeel-urdfdom-headers cmeel-cereal cmeel-simde)")
endif()
list(APPEND CMAKE_PREFIX_PATH "${POISE_CMEEL_PREFIX}")
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
  OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(_pybind11_dir)
  list(APPEND CMAKE_PREFIX_PATH "${_pybind11_dir}")
endif()
message(STATUS "poise: cmeel prefix ${POISE_CMEEL_PREFIX}")

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(pinocchio 4.1 REQUIRED)
find_package(proxsuite REQUIRED)   # the WBC / MPC QPs (dense ProxQP)

add_subdirectory(cpp)

if(POISE_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
  add_subdirectory(bench/cpp)
endif()

if(POISE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(tests/fuzz)
endif()
