#pragma once
// Short names for the C++ namespaces of the protos generated from the FDLs (SiLA 2 Part B: package
// sila2.<originator>.<category>.<feature identifier, lower case>.v<major version>), for the server
// and its tests: `using namespace labseq::sila::proto;`. The generated headers fill them.

namespace sila2::org::silastandard::core::silaservice::v1 {}
namespace sila2::org::silastandard::core::lockcontroller::v1 {}
namespace sila2::org::silastandard::core::simulationcontroller::v1 {}
namespace sila2::org::silastandard::core::commands::cancelcontroller::v1 {}
namespace sila2::org::silastandard::core::commands::pausecontroller::v1 {}
namespace sila2::org::labseq::robot::functionrunner::v1 {}
namespace sila2::org::labseq::robot::statemachineservice::v1 {}
namespace sila2::org::labseq::robot::emergencystopcontroller::v1 {}

namespace labseq::sila::proto {
namespace fw = sila2::org::silastandard;
namespace svc = sila2::org::silastandard::core::silaservice::v1;
namespace lockc = sila2::org::silastandard::core::lockcontroller::v1;
namespace simc = sila2::org::silastandard::core::simulationcontroller::v1;
namespace cancelc = sila2::org::silastandard::core::commands::cancelcontroller::v1;
namespace pausec = sila2::org::silastandard::core::commands::pausecontroller::v1;
namespace runner = sila2::org::labseq::robot::functionrunner::v1;
namespace smach = sila2::org::labseq::robot::statemachineservice::v1;
namespace estopc = sila2::org::labseq::robot::emergencystopcontroller::v1;
}  // namespace labseq::sila::proto
