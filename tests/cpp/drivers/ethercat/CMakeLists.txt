# EtherCAT-style layer: CiA 402 state machine, PDO mapping, UDP master + slave segment.
find_package(Threads REQUIRED)  # ethercat_udp_test serves one BRD from a second thread
poise_add_test(cia402_test cia402_test.cpp poise_ethercat)
poise_add_test(pdo_mapping_test pdo_mapping_test.cpp poise_ethercat)
poise_add_test(ethercat_udp_test ethercat_udp_test.cpp poise_ethercat Threads::Threads)
poise_add_test(sensor_pdo_test sensor_pdo_test.cpp poise_ethercat)
