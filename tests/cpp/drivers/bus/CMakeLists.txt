# ActuatorBus implementations against their device-side emulators over UDP loopback.
find_package(Threads REQUIRED)  # a device thread answers a real-time-style loop
poise_add_test(actuator_bus_test actuator_bus_test.cpp poise_bus)
poise_add_test(can_mit_bus_test can_mit_bus_test.cpp poise_emulation Threads::Threads)
poise_add_test(ethercat_bus_test ethercat_bus_test.cpp poise_emulation Threads::Threads)
