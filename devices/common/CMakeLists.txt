# The vocabulary every layer shares: Result/Error, ActionStatus, the SPSC ring, ForceSpec
# and the one units table (docs/CONVENTIONS.md).
labseq_add_library(labseq_common STATIC units.cpp)
