# Seeded link faults and the CAN transport decorator over UDP loopback.
poise_add_test(link_faults_test link_faults_test.cpp poise_emulation)
target_compile_options(link_faults_test PRIVATE -Wall -Wextra)
