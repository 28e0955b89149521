# Decoder fuzz harnesses (one per decoder): LLVMFuzzerTestOneInput + the
# deterministic driver fuzz_main.cpp (gcc has no libFuzzer). Built in the
# normal test build and, with POISE_SANITIZE_DRIVERS=ON, under ASan + UBSan.
# Inputs that once broke a decoder live in regressions/<harness>/ and are
# replayed first on every run.
set(POISE_FUZZ_RUNS 20000 CACHE STRING "mutated inputs per fuzz harness and ctest run")

function(poise_add_fuzz name)
  add_executable(${name} ${name}.cpp fuzz_main.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_definitions(${name} PRIVATE POISE_FUZZ_NAME="${name}"
                             POISE_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name} --runs ${POISE_FUZZ_RUNS} --seed 1)
endfunction()

poise_add_fuzz(mit_reply_fuzz poise_can)
poise_add_fuzz(mit_command_fuzz poise_can_emulation)
poise_add_fuzz(can_sensor_frame_fuzz poise_can)
poise_add_fuzz(can_udp_datagram_fuzz poise_can)
poise_add_fuzz(ethercat_frame_fuzz poise_ethercat)
poise_add_fuzz(pdo_unpack_fuzz poise_ethercat)
