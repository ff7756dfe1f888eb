# install(EXPORT) and a package config so a host program can find_package(labseq).
include(CMakePackageConfigHelpers)
