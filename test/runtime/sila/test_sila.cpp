// The SiLA 2 server (runtime/sila) through a gRPC C++ client built from the generated stubs: the
// SiLAService, the lock (refused without and with a wrong identifier, one lock with JSON-RPC), a
// run to the end with intermediate responses, pause/resume/cancel, the emergency stop, the defined
// errors, the Table II actions feature (generic API) and the FDL -> .proto mapping.
#include <doctest/doctest.h>
#include <google/protobuf/descriptor.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <cstdlib>
#include <fstream>

#include "CancelController.grpc.pb.h"
#include "EmergencyStopController.grpc.pb.h"
#include "FunctionRunner.grpc.pb.h"
#include "LockController.grpc.pb.h"
#include "PauseController.grpc.pb.h"
#include "SiLAService.grpc.pb.h"
#include "SimulationController.grpc.pb.h"
#include "StateMachineService.grpc.pb.h"
#include "runtime/sila/sila_error.hpp"
#include "runtime/sila/proto_packages.hpp"
#include "runtime/sila/sila_server.hpp"
#include "test/runtime/server/fixture.hpp"

namespace labseq::test {
namespace {

using namespace labseq::sila::proto;  // fw, svc, lockc, ... (runtime/sila/proto_packages.hpp)

constexpr const char* kLockKey = "sila-org.silastandard-core-lockcontroller-v1-metadata-lockidentifier-bin";

// The JSON-RPC rig and a SiLA 2 server over the same engine, and a plain channel to it.
struct SilaRig {
  Rig rig;
  std::unique_ptr<sila::SilaServer> sila;
  std::shared_ptr<grpc::Channel> channel;
  std::string identity;
  explicit SilaRig(const std::string& name, int ticks = 3)
      : rig(name, 0.002, {"test/runtime/server/scripts", "test/runtime/sila/scripts"}) {
    rig.robot.ticks = ticks;
    identity = rig.dir + "/journal.sila";
    start();
  }
  void start() {
    sila::SilaOptions o;
    o.port = 0;
    o.plain = true;
    o.identityFile = identity;
    o.log = [](const std::string&) {};
    sila = std::make_unique<sila::SilaServer>(o, *rig.engine);
    std::string why;
    if (!sila->start(why)) throw std::runtime_error("sila: " + why);
    channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(sila->port()), grpc::InsecureChannelCredentials());
  }
};

// A context carrying the lock identifier (or none).
std::unique_ptr<grpc::ClientContext> ctx(const std::string& lockId = {}) {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  if (!lockId.empty()) {
    lockc::Metadata_LockIdentifier m;
    m.mutable_lockidentifier()->set_value(lockId);
    c->AddMetadata(kLockKey, m.SerializeAsString());
  }
  return c;
}

// The SiLAError of a failed call.
fw::SiLAError silaError(const grpc::Status& st) {
  fw::SiLAError e;
  std::string bytes;
  REQUIRE_MESSAGE(sila::decodeSilaError(st, bytes), "status " << st.error_code() << ": " << st.error_message());
  REQUIRE(e.ParseFromString(bytes));
  return e;
}
std::string definedId(const grpc::Status& st) {
  auto e = silaError(st);
  REQUIRE_MESSAGE(e.has_definedexecutionerror(), e.DebugString());
  return e.definedexecutionerror().erroridentifier();
}

void lock(SilaRig& r, const std::string& id, int64_t timeout = 60) {
  auto stub = lockc::LockController::NewStub(r.channel);
  lockc::LockServer_Parameters p;
  p.mutable_lockidentifier()->set_value(id);
  p.mutable_timeout()->set_value(timeout);
  lockc::LockServer_Responses resp;
  auto st = stub->LockServer(ctx().get(), p, &resp);
  REQUIRE_MESSAGE(st.ok(), st.error_message());
}

// Starts RunFunction; the UUID, or the failed status.
grpc::Status run(SilaRig& r, const std::string& lockId, const std::string& function, std::vector<std::string> args, std::string& uuid) {
  auto stub = runner::FunctionRunner::NewStub(r.channel);
  runner::RunFunction_Parameters p;
  p.mutable_functionname()->set_value(function);
  for (auto& a : args) p.add_arguments()->set_value(a);
  fw::CommandConfirmation conf;
  auto st = stub->RunFunction(ctx(lockId).get(), p, &conf);
  uuid = conf.commandexecutionuuid().value();
  return st;
}

// Follows _Info to the end; the last status.
fw::ExecutionInfo::CommandStatus follow(SilaRig& r, const std::string& uuid, std::vector<fw::ExecutionInfo>* seen = nullptr) {
  auto stub = runner::FunctionRunner::NewStub(r.channel);
  fw::CommandExecutionUUID id;
  id.set_value(uuid);
  auto c = ctx();
  auto reader = stub->RunFunction_Info(c.get(), id);
  fw::ExecutionInfo info;
  fw::ExecutionInfo::CommandStatus last = fw::ExecutionInfo::waiting;
  while (reader->Read(&info)) {
    last = info.commandstatus();
    if (seen) seen->push_back(info);
  }
  REQUIRE(reader->Finish().ok());
  return last;
}

grpc::Status result(SilaRig& r, const std::string& uuid, runner::RunFunction_Responses& out) {
  auto stub = runner::FunctionRunner::NewStub(r.channel);
  fw::CommandExecutionUUID id;
  id.set_value(uuid);
  return stub->RunFunction_Result(ctx().get(), id, &out);
}

bool waitFor(const std::function<bool()>& f, double seconds = 10) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// A service of the generated protos (they register in the generated pool when linked).
const google::protobuf::ServiceDescriptor* service(const std::string& name) {
  const auto* d = google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(name);
  REQUIRE_MESSAGE(d, name);
  return d;
}

bool paused(SilaRig& r) {
  auto stub = pausec::PauseController::NewStub(r.channel);
  pausec::Get_Paused_Responses resp;
  REQUIRE(stub->Get_Paused(ctx().get(), pausec::Get_Paused_Parameters(), &resp).ok());
  return resp.paused().value();
}

}  // namespace

TEST_CASE("SiLAService: identity kept across restarts, every feature and its definition") {
  SilaRig r("sila-service");
  auto stub = svc::SiLAService::NewStub(r.channel);
  svc::Get_ServerUUID_Responses uuid;
  REQUIRE(stub->Get_ServerUUID(ctx().get(), svc::Get_ServerUUID_Parameters(), &uuid).ok());
  CHECK(uuid.serveruuid().value().size() == 36);
  CHECK(uuid.serveruuid().value() == r.sila->serverUuid());

  svc::SetServerName_Parameters name;
  name.mutable_servername()->set_value("robot 7");
  svc::SetServerName_Responses none;
  REQUIRE(stub->SetServerName(ctx().get(), name, &none).ok());

  svc::Get_ImplementedFeatures_Responses features;
  REQUIRE(stub->Get_ImplementedFeatures(ctx().get(), svc::Get_ImplementedFeatures_Parameters(), &features).ok());
  std::vector<std::string> ids;
  for (const auto& f : features.implementedfeatures()) ids.push_back(f.value());
  for (const char* want : {"org.silastandard/core/SiLAService/v1", "org.silastandard/core/LockController/v1", "org.silastandard/core.commands/CancelController/v1",
                           "org.silastandard/core.commands/PauseController/v1", "org.silastandard/core/SimulationController/v1", "org.labseq/robot/FunctionRunner/v1",
                           "org.labseq/robot/StateMachineService/v1", "org.labseq/robot/EmergencyStopController/v1", "org.labseq/robot/LabActions/v1"})
    CHECK_MESSAGE(std::find(ids.begin(), ids.end(), want) != ids.end(), want);
  for (const auto& id : ids) {
    svc::GetFeatureDefinition_Parameters p;
    p.mutable_featureidentifier()->set_value(id);
    svc::GetFeatureDefinition_Responses fdl;
    REQUIRE(stub->GetFeatureDefinition(ctx().get(), p, &fdl).ok());
    CHECK(fdl.featuredefinition().value().find("<Feature") != std::string::npos);
  }
  svc::GetFeatureDefinition_Parameters unknown;
  unknown.mutable_featureidentifier()->set_value("org.example/none/Nothing/v1");
  svc::GetFeatureDefinition_Responses fdl;
  CHECK(definedId(stub->GetFeatureDefinition(ctx().get(), unknown, &fdl)) == "org.silastandard/core/SiLAService/v1/DefinedExecutionError/UnimplementedFeature");

  const std::string before = r.sila->serverUuid();
  r.sila->stop();
  r.start();  // a restart reads the identity beside the journal
  CHECK(r.sila->serverUuid() == before);
  CHECK(r.sila->serverName() == "robot 7");
}

TEST_CASE("the lock: refused without and with a wrong identifier, one lock with JSON-RPC") {
  SilaRig r("sila-lock");
  std::string uuid;
  auto noMeta = run(r, "", "Tour", {}, uuid);
  auto e = silaError(noMeta);
  REQUIRE(e.has_frameworkerror());
  CHECK(e.frameworkerror().errortype() == fw::FrameworkError::INVALID_METADATA);
  CHECK(definedId(run(r, "not-locked", "Tour", {}, uuid)) == "org.silastandard/core/LockController/v1/DefinedExecutionError/InvalidLockIdentifier");

  lock(r, "lock-A");
  CHECK(definedId(run(r, "lock-B", "Tour", {}, uuid)) == "org.silastandard/core/LockController/v1/DefinedExecutionError/InvalidLockIdentifier");
  auto stub = lockc::LockController::NewStub(r.channel);
  lockc::LockServer_Parameters again;
  again.mutable_lockidentifier()->set_value("lock-B");
  lockc::LockServer_Responses lr;
  CHECK(definedId(stub->LockServer(ctx().get(), again, &lr)) == "org.silastandard/core/LockController/v1/DefinedExecutionError/ServerAlreadyLocked");
  // The JSON-RPC client is excluded while a SiLA client holds the lock...
  auto rpc = r.rig.client();
  json refused = call(*rpc, "lock.acquire");
  CHECK(errorCode(refused) == server::code::kLockRequired);
  CHECK(refused["error"]["message"].get<std::string>().find("SiLA 2 client") != std::string::npos);

  lockc::UnlockServer_Parameters wrong;
  wrong.mutable_lockidentifier()->set_value("lock-B");
  lockc::UnlockServer_Responses ur;
  CHECK(definedId(stub->UnlockServer(ctx().get(), wrong, &ur)) == "org.silastandard/core/LockController/v1/DefinedExecutionError/InvalidLockIdentifier");
  lockc::UnlockServer_Parameters right;
  right.mutable_lockidentifier()->set_value("lock-A");
  REQUIRE(stub->UnlockServer(ctx().get(), right, &ur).ok());
  // ... and a SiLA client while the JSON-RPC client holds it.
  REQUIRE(errorCode(call(*rpc, "lock.acquire")) == 0);
  CHECK(definedId(stub->LockServer(ctx().get(), again, &lr)) == "org.silastandard/core/LockController/v1/DefinedExecutionError/ServerAlreadyLocked");
  lockc::Get_IsLocked_Responses locked;
  REQUIRE(stub->Get_IsLocked(ctx().get(), lockc::Get_IsLocked_Parameters(), &locked).ok());
  CHECK(locked.islocked().value());
}

TEST_CASE("a run to the end with intermediate responses and its result") {
  SilaRig r("sila-run", 20);
  lock(r, "L");
  std::string uuid;
  REQUIRE(run(r, "L", "Tour", {}, uuid).ok());
  REQUIRE(uuid.size() == 36);
  auto stub = runner::FunctionRunner::NewStub(r.channel);
  fw::CommandExecutionUUID id;
  id.set_value(uuid);
  auto ic = ctx();
  auto intermediate = stub->RunFunction_Intermediate(ic.get(), id);
  std::vector<fw::ExecutionInfo> infos;
  CHECK(follow(r, uuid, &infos) == fw::ExecutionInfo::finishedSuccessfully);
  std::vector<runner::RunFunction_IntermediateResponses> steps;
  for (runner::RunFunction_IntermediateResponses m; intermediate->Read(&m);) steps.push_back(m);
  CHECK(intermediate->Finish().ok());
  REQUIRE(!steps.empty());
  CHECK(steps.back().steps().value() == 4);  // Tour: Drive, Grab, Drop, Back
  bool sawAction = false;
  for (const auto& s : steps) {
    CHECK(s.progress().value() >= 0);
    CHECK(s.progress().value() <= 1);
    sawAction = sawAction || s.action().value() == "Drive" || s.action().value() == "Grab";
  }
  CHECK(sawAction);
  runner::RunFunction_Responses res;
  REQUIRE(result(r, uuid, res).ok());
  CHECK(res.execution().value() > 0);
  CHECK(res.status().value() == "finished");
}

TEST_CASE("pause, resume and cancel of a running function") {
  SilaRig r("sila-pause", 1000);  // 2 s per motion
  lock(r, "L");
  std::string uuid;
  REQUIRE(run(r, "L", "Tour", {}, uuid).ok());
  auto pause = pausec::PauseController::NewStub(r.channel);
  pausec::Pause_Parameters p;
  p.mutable_commandexecutionuuid()->mutable_uuid()->set_value(uuid);
  pausec::Pause_Responses pr;
  CHECK(silaError(pause->Pause(ctx().get(), p, &pr)).has_frameworkerror());  // without the lock
  REQUIRE(pause->Pause(ctx("L").get(), p, &pr).ok());
  CHECK(waitFor([&] { return paused(r); }));
  pausec::Resume_Parameters rp;
  rp.mutable_commandexecutionuuid()->mutable_uuid()->set_value(uuid);
  pausec::Resume_Responses rr;
  REQUIRE(pause->Resume(ctx("L").get(), rp, &rr).ok());
  CHECK(waitFor([&] { return !paused(r); }));

  pausec::Pause_Parameters bogus;
  bogus.mutable_commandexecutionuuid()->mutable_uuid()->set_value("00000000-0000-4000-8000-000000000000");
  CHECK(definedId(pause->Pause(ctx("L").get(), bogus, &pr)) == "org.silastandard/core.commands/PauseController/v1/DefinedExecutionError/InvalidCommandExecutionUUID");

  auto cancel = cancelc::CancelController::NewStub(r.channel);
  cancelc::CancelCommand_Parameters cp;
  cp.mutable_commandexecutionuuid()->mutable_uuid()->set_value(uuid);
  cancelc::CancelCommand_Responses cr;
  REQUIRE(cancel->CancelCommand(ctx("L").get(), cp, &cr).ok());
  CHECK(follow(r, uuid) == fw::ExecutionInfo::finishedWithError);
  runner::RunFunction_Responses res;
  CHECK(definedId(result(r, uuid, res)) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/Aborted");
  CHECK(r.rig.robot.halts.load() > 0);  // the robot is stopped
}

TEST_CASE("the emergency stop: without the lock, latched, refused runs, reset with the lock") {
  SilaRig r("sila-estop", 1000);
  lock(r, "L");
  auto sm = smach::StateMachineService::NewStub(r.channel);
  auto sc = ctx();
  auto latched = sm->Subscribe_EmergencyStopLatched(sc.get(), smach::Subscribe_EmergencyStopLatched_Parameters());
  smach::Subscribe_EmergencyStopLatched_Responses first;
  REQUIRE(latched->Read(&first));
  CHECK_FALSE(first.emergencystoplatched().value());

  std::string uuid;
  REQUIRE(run(r, "L", "Tour", {}, uuid).ok());
  REQUIRE(waitFor([&] { return r.rig.robot.begun.load() > 0; }));
  auto estop = estopc::EmergencyStopController::NewStub(r.channel);
  estopc::EmergencyStop_Parameters ep;
  ep.mutable_reason()->set_value("test");
  estopc::EmergencyStop_Responses er;
  REQUIRE(estop->EmergencyStop(ctx().get(), ep, &er).ok());  // no lock needed
  smach::Subscribe_EmergencyStopLatched_Responses next;
  REQUIRE(latched->Read(&next));
  CHECK(next.emergencystoplatched().value());
  sc->TryCancel();
  CHECK(follow(r, uuid) == fw::ExecutionInfo::finishedWithError);
  runner::RunFunction_Responses res;
  CHECK(definedId(result(r, uuid, res)) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/Aborted");
  CHECK(definedId(run(r, "L", "Tour", {}, uuid)) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/EmergencyStopLatched");
  estopc::ResetEmergencyStop_Responses rr;
  CHECK(silaError(estop->ResetEmergencyStop(ctx().get(), estopc::ResetEmergencyStop_Parameters(), &rr)).has_frameworkerror());
  REQUIRE(estop->ResetEmergencyStop(ctx("L").get(), estopc::ResetEmergencyStop_Parameters(), &rr).ok());
  r.rig.robot.ticks = 3;
  REQUIRE(run(r, "L", "Grab", {}, uuid).ok());
  CHECK(follow(r, uuid) == fw::ExecutionInfo::finishedSuccessfully);
}

TEST_CASE("the defined errors of RunFunction, the state machine and the simulation controller") {
  SilaRig r("sila-errors", 1000);
  lock(r, "L");
  std::string uuid;
  CHECK(definedId(run(r, "L", "NoSuchThing", {}, uuid)) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/NoSuchFunction");
  auto refused = run(r, "L", "Back", {}, uuid);  // REQUIRES holding=free; it is charger
  if (refused.ok()) {
    CHECK(follow(r, uuid) == fw::ExecutionInfo::finishedWithError);
    runner::RunFunction_Responses res;
    refused = result(r, uuid, res);
  }
  CHECK(definedId(refused) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/StateRefused");
  CHECK(silaError(refused).definedexecutionerror().message().find("holding") != std::string::npos);

  REQUIRE(run(r, "L", "Tour", {}, uuid).ok());
  std::string second;
  auto busy = run(r, "L", "Grab", {}, second);
  CHECK(definedId(busy) == "org.labseq/robot/FunctionRunner/v1/DefinedExecutionError/Busy");
  // The JSON-RPC front end sees the same execution: one loop.
  auto rpc = r.rig.client();
  CHECK(call(*rpc, "status")["result"].value("state", "") == "running");

  auto sm = smach::StateMachineService::NewStub(r.channel);
  smach::SetAttribute_Parameters sp;
  sp.mutable_attribute()->set_value("gripper");
  sp.mutable_value()->set_value("tube");
  sp.mutable_reason()->set_value("test");
  smach::SetAttribute_Responses sr;
  CHECK(definedId(sm->SetAttribute(ctx("L").get(), sp, &sr)).find("org.labseq/robot/StateMachineService/v1/DefinedExecutionError/") == 0);

  auto cancel = cancelc::CancelController::NewStub(r.channel);
  cancelc::CancelAll_Responses cr;
  REQUIRE(cancel->CancelAll(ctx("L").get(), cancelc::CancelAll_Parameters(), &cr).ok());
  CHECK(follow(r, uuid) == fw::ExecutionInfo::finishedWithError);

  sp.mutable_attribute()->set_value("nonesuch");
  CHECK(definedId(sm->SetAttribute(ctx("L").get(), sp, &sr)) == "org.labseq/robot/StateMachineService/v1/DefinedExecutionError/InvalidAttribute");

  auto sim = simc::SimulationController::NewStub(r.channel);
  simc::StartRealMode_Responses real;
  CHECK(definedId(sim->StartRealMode(ctx("L").get(), simc::StartRealMode_Parameters(), &real)) == "org.silastandard/core/SimulationController/v1/DefinedExecutionError/StartRealModeFailed");
  simc::Get_SimulationMode_Responses mode;
  REQUIRE(sim->Get_SimulationMode(ctx().get(), simc::Get_SimulationMode_Parameters(), &mode).ok());
  CHECK(mode.simulationmode().value());
}

TEST_CASE("the actions feature: made from the database, valid FDL, each action a command (generic API)") {
  SilaRig r("sila-actions");
  auto stub = svc::SiLAService::NewStub(r.channel);
  svc::GetFeatureDefinition_Parameters p;
  p.mutable_featureidentifier()->set_value("org.labseq/robot/LabActions/v1");
  svc::GetFeatureDefinition_Responses fdl;
  REQUIRE(stub->GetFeatureDefinition(ctx().get(), p, &fdl).ok());
  const std::string& text = fdl.featuredefinition().value();
  CHECK(text.find("<Identifier>Park</Identifier>") != std::string::npos);
  CHECK(text.find("<Identifier>Tour</Identifier>") == std::string::npos);  // not in an actions/ folder
  const std::string file = r.rig.dir + "/LabActions.sila.xml";
  std::ofstream(file) << text;
  const std::string cmd = "xmllint --noout --schema runtime/sila/standard/schema/FeatureDefinition.xsd " + file + " 2>/dev/null";
  CHECK(std::system(cmd.c_str()) == 0);

  lock(r, "L");
  grpc::GenericStub generic(r.channel);
  auto unary = [&](const std::string& method, const std::string& request, std::string& response, const std::string& lockId) {
    auto c = ctx(lockId);
    grpc::Slice slice(request);
    grpc::ByteBuffer in(&slice, 1), out;
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    grpc::Status status;
    generic.UnaryCall(c.get(), method, grpc::StubOptions(), &in, &out, [&](grpc::Status s) {
      std::lock_guard<std::mutex> g(mu);
      status = s;
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> g(mu);
    cv.wait(g, [&] { return done; });
    std::vector<grpc::Slice> slices;
    response.clear();
    if (status.ok() && out.Dump(&slices).ok())
      for (auto& s : slices) response.append(reinterpret_cast<const char*>(s.begin()), s.size());
    return status;
  };
  std::string bytes;
  CHECK(silaError(unary("/sila2.org.labseq.robot.labactions.v1.LabActions/Park", "", bytes, "")).has_frameworkerror());
  REQUIRE(unary("/sila2.org.labseq.robot.labactions.v1.LabActions/Park", "", bytes, "L").ok());
  fw::CommandConfirmation conf;
  REQUIRE(conf.ParseFromString(bytes));
  fw::CommandExecutionUUID id;
  id.set_value(conf.commandexecutionuuid().value());
  grpc::Status st;
  for (int i = 0; i < 500; ++i) {  // _Result until it has finished
    st = unary("/sila2.org.labseq.robot.labactions.v1.LabActions/Park_Result", id.SerializeAsString(), bytes, "");
    if (st.ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(st.ok());
  runner::RunFunction_Responses res;  // the same shape
  REQUIRE(res.ParseFromString(bytes));
  CHECK(res.execution().value() > 0);
  CHECK(res.status().value() == "finished");
}

TEST_CASE("the generated protos follow SiLA 2 Part B") {
  const auto* silaService = service("sila2.org.silastandard.core.silaservice.v1.SiLAService");
  CHECK(silaService->full_name() == "sila2.org.silastandard.core.silaservice.v1.SiLAService");
  const auto* name = silaService->FindMethodByName("Get_ServerName");
  REQUIRE(name);
  CHECK(name->input_type()->name() == "Get_ServerName_Parameters");
  CHECK(name->output_type()->name() == "Get_ServerName_Responses");
  CHECK(name->output_type()->field(0)->name() == "ServerName");
  CHECK(name->output_type()->field(0)->message_type()->full_name() == "sila2.org.silastandard.String");
  const auto* features = silaService->FindMethodByName("Get_ImplementedFeatures");
  REQUIRE(features);
  CHECK(features->output_type()->field(0)->is_repeated());

  const auto* run = service("sila2.org.labseq.robot.functionrunner.v1.FunctionRunner");
  const auto* start = run->FindMethodByName("RunFunction");
  REQUIRE(start);
  CHECK(start->output_type()->full_name() == "sila2.org.silastandard.CommandConfirmation");
  const auto* info = run->FindMethodByName("RunFunction_Info");
  REQUIRE(info);
  CHECK(info->server_streaming());
  CHECK(info->input_type()->full_name() == "sila2.org.silastandard.CommandExecutionUUID");
  CHECK(info->output_type()->full_name() == "sila2.org.silastandard.ExecutionInfo");
  const auto* inter = run->FindMethodByName("RunFunction_Intermediate");
  REQUIRE(inter);
  CHECK(inter->server_streaming());
  CHECK(inter->output_type()->name() == "RunFunction_IntermediateResponses");
  REQUIRE(run->FindMethodByName("RunFunction_Result"));
  CHECK(run->FindMethodByName("RunFunction_Result")->output_type()->name() == "RunFunction_Responses");
  const auto* list = run->FindMethodByName("Get_InvokableFunctions")->output_type();
  CHECK(list->field(0)->message_type()->name() == "InvokableFunctions_Struct");  // a structure nests its message

  const auto* attrs = service("sila2.org.labseq.robot.statemachineservice.v1.StateMachineService")->FindMethodByName("Subscribe_Attributes");
  REQUIRE(attrs);
  CHECK(attrs->server_streaming());
  const auto* meta = service("sila2.org.silastandard.core.lockcontroller.v1.LockController")->FindMethodByName("Get_FCPAffectedByMetadata_LockIdentifier");
  REQUIRE(meta);
  CHECK(meta->file()->FindMessageTypeByName("Metadata_LockIdentifier"));
  CHECK(service("sila2.org.silastandard.core.commands.cancelcontroller.v1.CancelController")->file()->package() == "sila2.org.silastandard.core.commands.cancelcontroller.v1");
}

}  // namespace labseq::test
