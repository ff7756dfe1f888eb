# labseq_sila_discovery: what a SiLA 2 server needs around its gRPC port (SiLA 2 Part B): the
# mDNS/DNS-SD announcement through the Avahi daemon (discovery.*) and the self-signed certificate
# kept beside the journal (certificate.*). Avahi from libavahi-client-dev, found with pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVAHI_CLIENT REQUIRED IMPORTED_TARGET avahi-client)
find_package(OpenSSL REQUIRED)

labseq_add_library(labseq_sila_discovery STATIC discovery.cpp certificate.cpp)
target_link_libraries(labseq_sila_discovery PRIVATE PkgConfig::AVAHI_CLIENT OpenSSL::Crypto)
