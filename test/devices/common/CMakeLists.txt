# The shared vocabulary (devices/common): Result/Error and ActionStatus, the SPSC ring, the units
# table and its parser, and that every text format (a .seq quantity, a device-block property, the
# lab map, the vision lab data) agrees with it.
labseq_add_test(labseq_test_common
  SOURCES
    test_result.cpp
    test_spsc_ring.cpp
    test_worker_slot.cpp
    test_units.cpp
    test_formats_agree.cpp
    test_copy_text.cpp
  LIBS labseq_common labseq_lab labseq_platform labseq_vision labseq_runtime labseq_builtins)
