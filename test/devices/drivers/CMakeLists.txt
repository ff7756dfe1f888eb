# The drivers for real devices (devices/platform/sick_lms*, devices/arm/ati_netft*,
# devices/arm/modbus_gripper*), each against a responder in the test process that speaks the
# device's documented protocol.
labseq_add_test(labseq_test_drivers
  SOURCES
    test_sick_lms.cpp
    test_ati_netft.cpp
    test_modbus_gripper.cpp
    test_modbus_rtu.cpp
  LIBS labseq_platform labseq_arm PkgConfig::LIBMODBUS)
labseq_add_bench(bench_drivers SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_drivers.cpp LIBS labseq_platform benchmark::benchmark)
