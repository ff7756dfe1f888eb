#include "runtime/sila/sila_server.hpp"

#include <google/protobuf/unknown_field_set.h>
#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/security/server_credentials.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "CancelController.pb.h"
#include "EmergencyStopController.pb.h"
#include "FunctionRunner.pb.h"
#include "LockController.pb.h"
#include "PauseController.pb.h"
#include "SiLAFramework.pb.h"
#include "SiLAService.pb.h"
#include "SimulationController.pb.h"
#include "StateMachineService.pb.h"
#include "lang/statecheck.hpp"
#include "runtime/control/engine.hpp"
#include "runtime/sila/actions_feature.hpp"
#include "runtime/sila/features.hpp"
#include "runtime/sila/proto_packages.hpp"
#include "runtime/sila/server_identity.hpp"
#include "runtime/sila/sila_error.hpp"

namespace labseq::sila {

using namespace labseq::sila::proto;  // fw, svc, lockc, ... (runtime/sila/proto_packages.hpp)
using control::CmdKind;
using control::Command;
using control::EvKind;
using control::Event;
using control::json;
using Clock = std::chrono::steady_clock;

namespace {
constexpr const char* kSiLAService = "org.silastandard/core/SiLAService/v1";
constexpr const char* kLockController = "org.silastandard/core/LockController/v1";
constexpr const char* kSimulation = "org.silastandard/core/SimulationController/v1";
constexpr const char* kCancel = "org.silastandard/core.commands/CancelController/v1";
constexpr const char* kPause = "org.silastandard/core.commands/PauseController/v1";
constexpr const char* kRunner = "org.labseq/robot/FunctionRunner/v1";
constexpr const char* kStateMachine = "org.labseq/robot/StateMachineService/v1";
constexpr const char* kEstop = "org.labseq/robot/EmergencyStopController/v1";
// The LockIdentifier metadata's gRPC key (Part B: "sila-" + the fully qualified metadata
// identifier, lower case, "/" as "-", + "-bin" for its serialized Metadata_LockIdentifier).
constexpr const char* kLockMetadataKey = "sila-org.silastandard-core-lockcontroller-v1-metadata-lockidentifier-bin";
constexpr const char* kLockOwner = "sila";  // the control lock's owner for every SiLA client: the identifier proves it
constexpr auto kExecutionLifetime = std::chrono::minutes(30);  // a finished execution's UUID is kept this long

// The fully qualified identifier of a call, as the lock's affected calls list them.
std::string qualifiedCommand(const char* feature, const std::string& command) { return std::string(feature) + "/Command/" + command; }

fw::String str(const std::string& s) {
  fw::String v;
  v.set_value(s);
  return v;
}

std::string engineDetails(const json& data) { return data.is_null() ? std::string() : " (details: " + data.dump() + ")"; }

// The loop's error code as a defined execution error of `feature` (FunctionRunner or LabActions).
grpc::Status runError(const std::string& feature, const std::string& parameterPrefix, int code, const std::string& message, const json& data) {
  namespace c = control::code;
  const std::string text = message + engineDetails(data);
  switch (code) {
    case c::kBusy: return definedError(feature, "Busy", text);
    case c::kStateRefused: return definedError(feature, "StateRefused", text);
    case c::kCheckRefused: return definedError(feature, "CheckRefused", text);
    case c::kDeviceFault: return definedError(feature, "DeviceFault", text);
    case c::kEmergencyStop: return definedError(feature, "EmergencyStopLatched", text);
    case c::kNoSuchFunction:
    case c::kOperatorOnly: return definedError(feature, "NoSuchFunction", text);
    case c::kAborted: return definedError(feature, "Aborted", text);
    case c::kExecutionFailed:
    case c::kInterrupted: return definedError(feature, "ExecutionFailed", text);
    case c::kInvalidParams: return validationError(parameterPrefix + "Arguments", text);
    default: return undefinedError(text);
  }
}

fw::Duration duration(double s) {
  fw::Duration d;
  if (!(s > 0)) return d;
  d.set_seconds(static_cast<int64_t>(s));
  d.set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
  return d;
}
}  // namespace

// ---- one call -----------------------------------------------------------------------------------

// Every call is a bidi reactor of the generic API: it reads the one request, then the handler
// answers once (unary) or writes a stream (observable properties, _Info, _Intermediate) until
// the end. write() and finish() may come from any thread.
class Call : public grpc::ServerGenericBidiReactor {
 public:
  Call(SilaServer::Impl& server, grpc::GenericCallbackServerContext* ctx) : server_(server), ctx_(ctx) { StartRead(&request_); }
  const std::string& method() const { return ctx_->method(); }
  const grpc::GenericCallbackServerContext& context() const { return *ctx_; }
  bool parse(google::protobuf::Message& m) {
    std::vector<grpc::Slice> slices;
    if (!request_.Dump(&slices).ok()) return false;
    std::string bytes;
    for (auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
    return m.ParseFromString(bytes);
  }
  std::string requestBytes() {
    std::vector<grpc::Slice> slices;
    std::string bytes;
    if (request_.Dump(&slices).ok())
      for (auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
    return bytes;
  }
  void write(const google::protobuf::Message& m) {
    std::lock_guard<std::mutex> g(mu_);
    if (finishing_) return;
    const std::string bytes = m.SerializeAsString();
    grpc::Slice slice(bytes);
    queue_.emplace_back(&slice, 1);
    if (!writing_) startNext();
  }
  void reply(const google::protobuf::Message& m) {
    write(m);
    finish(grpc::Status::OK);
  }
  // Ends the call once what is queued is written.
  void finish(grpc::Status st) {
    std::lock_guard<std::mutex> g(mu_);
    if (finishing_) return;
    finishing_ = true;
    final_ = std::move(st);
    if (!writing_) Finish(final_);
  }
  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> g(mu_);
    queue_.pop_front();
    writing_ = false;
    if (!ok) {
      queue_.clear();
      if (!finishing_) {
        finishing_ = true;
        final_ = grpc::Status::CANCELLED;
      }
    }
    if (!queue_.empty()) startNext();
    else if (finishing_) Finish(final_);
  }
  void OnCancel() override { finish(grpc::Status::CANCELLED); }
  void OnDone() override;

 private:
  void startNext() {  // with mu_ held
    writing_ = true;
    StartWrite(&queue_.front());
  }
  SilaServer::Impl& server_;
  grpc::GenericCallbackServerContext* ctx_;
  grpc::ByteBuffer request_;
  std::mutex mu_;
  std::deque<grpc::ByteBuffer> queue_;  // references stay valid while others are appended
  bool writing_ = false, finishing_ = false;
  grpc::Status final_;
};

// ---- the server -------------------------------------------------------------------------------

struct SilaServer::Impl : grpc::CallbackGenericService {
  Impl(SilaOptions o, control::Engine& e) : options(std::move(o)), engine(e), lock(e.controlLock()) {}

  SilaOptions options;
  control::Engine& engine;
  control::ControlLock& lock;
  ServerIdentity identity;
  std::unique_ptr<grpc::Server> server;
  int boundPort = 0;
  int channel = -1;
  std::thread events;
  std::atomic<bool> quit{false};

  // Everything below: under mu.
  std::mutex mu;
  json status = json{{"state", "idle"}, {"estop", false}, {"attributes", json::object()}};
  std::shared_ptr<const vm::Program> program;
  ActionsFeature actions;
  // An observable command's execution, by its CommandExecutionUUID.
  struct Execution {
    std::string feature;  // whose defined errors it raises (FunctionRunner or LabActions)
    std::string function;
    uint64_t ticket = 0;
    int64_t id = 0;  // the loop's execution (0 until it started)
    fw::ExecutionInfo::CommandStatus state = fw::ExecutionInfo::waiting;
    double fraction = 0, remaining = -1;
    json progress;  // the last progress
    json error;     // when it ended with one
    Clock::time_point ended{};
    std::set<Call*> info, intermediate;  // the streams following it
  };
  std::map<std::string, Execution> executions;
  std::map<uint64_t, std::string> byTicket;
  std::map<int64_t, std::string> byId;
  // Unary calls waiting for the loop's reply, by ticket.
  struct Pending {
    Call* call;
    std::function<void(Call&, const Event&)> done;
  };
  std::map<uint64_t, Pending> pending;
  std::set<Call*> attributeSubs, estopSubs;
  bool simulationMode = true;

  void log(const std::string& s) {
    if (options.log) options.log(s);
    else std::cerr << "labseq serve: SiLA 2: " << s << std::endl;
  }

  grpc::ServerGenericBidiReactor* CreateReactor(grpc::GenericCallbackServerContext* ctx) override { return new Call(*this, ctx); }

  void forget(Call* c) {
    std::lock_guard<std::mutex> g(mu);
    attributeSubs.erase(c);
    estopSubs.erase(c);
    for (auto& [uuid, x] : executions) x.info.erase(c), x.intermediate.erase(c);
    for (auto& [t, p] : pending)
      if (p.call == c) p.call = nullptr;  // the reply still completes the bookkeeping
  }

  // The lock identifier the call carries, or an error status when the call needs the lock and
  // does not hold it with that identifier.
  std::optional<grpc::Status> lockRefusal(const Call& call) {
    const auto& md = call.context().client_metadata();
    auto it = md.find(kLockMetadataKey);
    if (it == md.end())
      return frameworkError(Framework::InvalidMetadata, "this call is lock protected: send the LockIdentifier metadata (" + std::string(kLockMetadataKey) +
                                                            ") after LockController.LockServer");
    lockc::Metadata_LockIdentifier m;
    if (!m.ParseFromArray(it->second.data(), static_cast<int>(it->second.size())))
      return frameworkError(Framework::InvalidMetadata, "the LockIdentifier metadata is not a serialized Metadata_LockIdentifier message");
    if (lock.holdsAndRenew(kLockOwner, m.lockidentifier().value())) return std::nullopt;
    auto h = lock.holder();
    return definedError(kLockController, "InvalidLockIdentifier",
                        h ? "the control lock is held by " + h->peer + (h->owner == kLockOwner ? " with another lock identifier" : " (over JSON-RPC)")
                          : std::string("the server is not locked: lock it with LockController.LockServer first (labseq runs functions only for the lock's holder)"));
  }

  // Submits `c`; `done` runs on the event thread with the loop's reply.
  void submit(Call& call, Command&& c, std::function<void(Call&, const Event&)> done) {
    const uint64_t ticket = engine.newTicket();
    c.ticket = ticket;
    c.who = "SiLA 2 client " + call.context().peer();
    {
      std::lock_guard<std::mutex> g(mu);
      pending[ticket] = {&call, std::move(done)};
    }
    if (!engine.submit(std::move(c))) {
      std::lock_guard<std::mutex> g(mu);
      pending.erase(ticket);
      call.finish(undefinedError("overloaded: the runtime loop's command queue is full; retry"));
    }
  }

  void dispatch(Call& call);
  void serviceCall(Call& call, const std::string& feature, const std::string& op);
  void startRun(Call& call, const std::string& feature, const std::string& function, std::vector<std::string> args);
  void observe(Call& call, const std::string& feature, const std::string& op);
  void drain();
  void onEvent(Event& e);
  void publishStatus(const json& old);
  void writeInfo(Call& c, const Execution& x);
  void writeIntermediate(Call& c, const Execution& x);
  void finishResult(Call& c, const Execution& x);
  void sweep();
  fw::ExecutionInfo info(const Execution& x) const;
  const std::string* featureText(const std::string& qualified);
};

void Call::OnReadDone(bool ok) {
  if (!ok) return finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "no request message"));
  server_.dispatch(*this);
}

void Call::OnDone() {
  server_.forget(this);
  delete this;
}

const std::string* SilaServer::Impl::featureText(const std::string& qualified) {
  for (const auto& f : builtinFeatures())
    if (f.qualifiedId == qualified) return &f.fdl;
  if (qualified == kActionsFeature) return &actions.fdl;
  return nullptr;
}

// "/sila2.org.silastandard.core.silaservice.v1.SiLAService/Get_ServerName" -> service, operation.
void SilaServer::Impl::dispatch(Call& call) {
  const std::string& m = call.method();
  const auto slash = m.rfind('/');
  if (m.empty() || m[0] != '/' || slash == 0 || slash == std::string::npos)
    return call.finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "not a gRPC method: " + m));
  const std::string service = m.substr(1, slash - 1), op = m.substr(slash + 1);
  static const std::map<std::string, std::string> services = {
      {"sila2.org.silastandard.core.silaservice.v1.SiLAService", kSiLAService},
      {"sila2.org.silastandard.core.lockcontroller.v1.LockController", kLockController},
      {"sila2.org.silastandard.core.simulationcontroller.v1.SimulationController", kSimulation},
      {"sila2.org.silastandard.core.commands.cancelcontroller.v1.CancelController", kCancel},
      {"sila2.org.silastandard.core.commands.pausecontroller.v1.PauseController", kPause},
      {"sila2.org.labseq.robot.functionrunner.v1.FunctionRunner", kRunner},
      {"sila2.org.labseq.robot.statemachineservice.v1.StateMachineService", kStateMachine},
      {"sila2.org.labseq.robot.emergencystopcontroller.v1.EmergencyStopController", kEstop},
      {kActionsService, kActionsFeature},
  };
  auto it = services.find(service);
  if (it == services.end()) return call.finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "no such SiLA feature service: " + service));
  serviceCall(call, it->second, op);
}

void SilaServer::Impl::serviceCall(Call& call, const std::string& feature, const std::string& op) {
  auto bad = [&](const char* what) { call.finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, std::string("cannot parse the ") + what + " message")); };
  auto unimplemented = [&] { call.finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, feature + " has no call " + op)); };
  auto needLock = [&]() -> bool {
    if (auto refusal = lockRefusal(call)) {
      call.finish(*refusal);
      return false;
    }
    return true;
  };

  if (feature == kSiLAService) {
    if (op == "GetFeatureDefinition") {
      svc::GetFeatureDefinition_Parameters p;
      if (!call.parse(p)) return bad("GetFeatureDefinition_Parameters");
      std::lock_guard<std::mutex> g(mu);
      const std::string* fdl = featureText(p.featureidentifier().value());
      if (!fdl)
        return call.finish(definedError(kSiLAService, "UnimplementedFeature",
                                        "'" + p.featureidentifier().value() + "' is not implemented here (see ImplementedFeatures)"));
      svc::GetFeatureDefinition_Responses r;
      *r.mutable_featuredefinition() = str(*fdl);
      return call.reply(r);
    }
    if (op == "SetServerName") {
      svc::SetServerName_Parameters p;
      if (!call.parse(p)) return bad("SetServerName_Parameters");
      const std::string& name = p.servername().value();
      if (name.empty() || name.size() > 255)
        return call.finish(validationError(std::string(kSiLAService) + "/Command/SetServerName/Parameter/ServerName", "the name must have 1 to 255 characters"));
      std::string why;
      std::lock_guard<std::mutex> g(mu);
      ServerIdentity next{identity.uuid, name};
      if (!saveIdentity(options.identityFile, next, why)) return call.finish(undefinedError(why));
      identity = next;
      return call.reply(svc::SetServerName_Responses());
    }
    auto property = [&](auto r, auto set) {
      set(r);
      call.reply(r);
    };
    std::lock_guard<std::mutex> g(mu);
    if (op == "Get_ServerName") return property(svc::Get_ServerName_Responses(), [&](auto& r) { *r.mutable_servername() = str(identity.name); });
    if (op == "Get_ServerType") return property(svc::Get_ServerType_Responses(), [&](auto& r) { *r.mutable_servertype() = str("LabseqMobileRobot"); });
    if (op == "Get_ServerUUID") return property(svc::Get_ServerUUID_Responses(), [&](auto& r) { *r.mutable_serveruuid() = str(identity.uuid); });
    if (op == "Get_ServerDescription")
      return property(svc::Get_ServerDescription_Responses(), [&](auto& r) { *r.mutable_serverdescription() = str(options.description); });
    if (op == "Get_ServerVersion") return property(svc::Get_ServerVersion_Responses(), [&](auto& r) { *r.mutable_serverversion() = str(options.version); });
    if (op == "Get_ServerVendorURL") return property(svc::Get_ServerVendorURL_Responses(), [&](auto& r) { *r.mutable_servervendorurl() = str(options.vendorUrl); });
    if (op == "Get_ImplementedFeatures")
      return property(svc::Get_ImplementedFeatures_Responses(), [&](auto& r) {
        for (const auto& f : builtinFeatures()) *r.add_implementedfeatures() = str(f.qualifiedId);
        *r.add_implementedfeatures() = str(kActionsFeature);
      });
    return unimplemented();
  }

  if (feature == kLockController) {
    if (op == "LockServer") {
      lockc::LockServer_Parameters p;
      if (!call.parse(p)) return bad("LockServer_Parameters");
      const std::string& id = p.lockidentifier().value();
      if (id.empty()) return call.finish(validationError(std::string(kLockController) + "/Command/LockServer/Parameter/LockIdentifier", "the lock identifier is empty"));
      if (p.timeout().value() < 0)
        return call.finish(validationError(std::string(kLockController) + "/Command/LockServer/Parameter/Timeout", "the timeout must be 0 (none) or more seconds"));
      auto grant = lock.acquire(kLockOwner, "SiLA 2 client " + call.context().peer(), static_cast<double>(p.timeout().value()), id, {}, true);
      if (!grant.granted) return call.finish(definedError(kLockController, "ServerAlreadyLocked", "the control lock is held by " + grant.peer));
      log("control lock granted to SiLA 2 client " + call.context().peer() + " (timeout " + std::to_string(p.timeout().value()) + " s)");
      return call.reply(lockc::LockServer_Responses());
    }
    if (op == "UnlockServer") {
      lockc::UnlockServer_Parameters p;
      if (!call.parse(p)) return bad("UnlockServer_Parameters");
      auto h = lock.holder();
      if (!h) return call.finish(definedError(kLockController, "ServerNotLocked", "the server is not locked"));
      if (!lock.release(kLockOwner, p.lockidentifier().value()))
        return call.finish(definedError(kLockController, "InvalidLockIdentifier", h->owner == kLockOwner ? "not the lock identifier the server was locked with" : "the control lock is held over JSON-RPC by " + h->peer));
      return call.reply(lockc::UnlockServer_Responses());
    }
    if (op == "Get_IsLocked") {
      lockc::Get_IsLocked_Responses r;
      r.mutable_islocked()->set_value(lock.holder().has_value());
      return call.reply(r);
    }
    if (op == "Get_FCPAffectedByMetadata_LockIdentifier") {
      lockc::Get_FCPAffectedByMetadata_LockIdentifier_Responses r;
      for (const char* f : {kRunner, kStateMachine, kCancel, kPause, kSimulation, kActionsFeature}) *r.add_affectedcalls() = str(f);
      *r.add_affectedcalls() = str(qualifiedCommand(kEstop, "ResetEmergencyStop"));
      return call.reply(r);
    }
    return unimplemented();
  }

  if (feature == kSimulation) {
    if (op == "Get_SimulationMode") {
      simc::Get_SimulationMode_Responses r;
      r.mutable_simulationmode()->set_value(options.simulated);
      return call.reply(r);
    }
    if (!needLock()) return;
    if (op == "StartSimulationMode") {
      if (!options.simulated) return call.finish(definedError(kSimulation, "StartSimulationModeFailed", "this server drives the real robot; restart labseq serve on the simulated lab"));
      return call.reply(simc::StartSimulationMode_Responses());
    }
    if (op == "StartRealMode") {
      if (options.simulated)
        return call.finish(definedError(kSimulation, "StartRealModeFailed", "this server runs the simulated lab: no real robot is linked into this labseq serve"));
      return call.reply(simc::StartRealMode_Responses());
    }
    return unimplemented();
  }

  if (feature == kEstop) {
    if (op == "EmergencyStop") {  // anyone, without the lock, like the JSON-RPC estop
      estopc::EmergencyStop_Parameters p;
      if (!call.parse(p)) return bad("EmergencyStop_Parameters");
      engine.requestEstop();  // the loop halts the robot before its next poll, even if the queue is full
      log("EMERGENCY STOP from SiLA 2 client " + call.context().peer());
      Command c;
      c.kind = CmdKind::EStop;
      c.text = p.reason().value();
      return submit(call, std::move(c), [](Call& k, const Event&) { k.reply(estopc::EmergencyStop_Responses()); });
    }
    if (op == "ResetEmergencyStop") {
      if (!needLock()) return;
      log("emergency stop reset by SiLA 2 client " + call.context().peer());
      Command c;
      c.kind = CmdKind::EStopReset;
      return submit(call, std::move(c), [](Call& k, const Event&) { k.reply(estopc::ResetEmergencyStop_Responses()); });
    }
    return unimplemented();
  }

  if (feature == kStateMachine) {
    if (op == "Subscribe_Attributes" || op == "Subscribe_EmergencyStopLatched") {
      std::lock_guard<std::mutex> g(mu);
      if (op == "Subscribe_Attributes") {
        smach::Subscribe_Attributes_Responses r;
        const json attributes = status.value("attributes", json::object());
        for (auto& [k, v] : attributes.items()) {
          auto* a = r.add_attributes();
          *a->mutable_attribute() = str(k);
          *a->mutable_value() = str(v.is_string() ? v.get<std::string>() : v.dump());
        }
        call.write(r);
        attributeSubs.insert(&call);
      } else {
        smach::Subscribe_EmergencyStopLatched_Responses r;
        r.mutable_emergencystoplatched()->set_value(status.value("estop", false));
        call.write(r);
        estopSubs.insert(&call);
      }
      return;
    }
    if (op == "SetAttribute") {
      smach::SetAttribute_Parameters p;
      if (!call.parse(p)) return bad("SetAttribute_Parameters");
      if (!needLock()) return;
      if (p.reason().value().empty())
        return call.finish(validationError(std::string(kStateMachine) + "/Command/SetAttribute/Parameter/Reason", "give the reason for the override (it is journaled)"));
      log("SetAttribute " + p.attribute().value() + "=" + p.value().value() + " asked by SiLA 2 client " + call.context().peer() + ": " + p.reason().value());
      Command c;
      c.kind = CmdKind::StateSet;
      c.text = p.attribute().value();
      c.value = p.value().value();
      c.args.push_back(p.reason().value());
      return submit(call, std::move(c), [](Call& k, const Event& e) {
        if (e.ok) return k.reply(smach::SetAttribute_Responses());
        const char* id = e.error.code == control::code::kBusy ? "Busy" : e.error.code == control::code::kInvalidParams ? "InvalidAttribute" : "JournalUnwritable";
        k.finish(definedError(kStateMachine, id, e.error.message + engineDetails(e.error.data)));
      });
    }
    return unimplemented();
  }

  if (feature == kCancel || feature == kPause) {
    if (op == "Get_Paused") {  // a property: not lock protected
      pausec::Get_Paused_Responses r;
      std::lock_guard<std::mutex> g(mu);
      r.mutable_paused()->set_value(status.value("state", "") == "paused");
      return call.reply(r);
    }
    if (!needLock()) return;
    std::string uuid;
    if (op == "CancelCommand") {
      cancelc::CancelCommand_Parameters p;
      if (!call.parse(p)) return bad("CancelCommand_Parameters");
      uuid = p.commandexecutionuuid().uuid().value();
    } else if (op == "Pause" || op == "Resume") {
      pausec::Pause_Parameters p;  // Pause and Resume take the same parameter
      if (!call.parse(p)) return bad("Pause_Parameters");
      uuid = p.commandexecutionuuid().uuid().value();
    } else if (op != "CancelAll") {
      return unimplemented();
    }
    Command c;
    if (op != "CancelAll") {
      std::lock_guard<std::mutex> g(mu);
      auto it = executions.find(uuid);
      if (it == executions.end()) return call.finish(definedError(feature, "InvalidCommandExecutionUUID", "no execution '" + uuid + "' on this server"));
      if (it->second.state != fw::ExecutionInfo::running && it->second.state != fw::ExecutionInfo::waiting)
        return call.finish(definedError(feature, feature == kPause ? "InvalidCommandState" : "InvalidCommandExecutionUUID", "execution '" + uuid + "' has ended"));
      const bool isPaused = status.value("state", "") == "paused" && status.value("execution", json()) == json(it->second.id);
      if (op == "Pause" && isPaused) return call.finish(definedError(kPause, "InvalidCommandState", "execution '" + uuid + "' is paused already"));
      if (op == "Resume" && !isPaused) return call.finish(definedError(kPause, "InvalidCommandState", "execution '" + uuid + "' is not paused"));
    }
    c.kind = op == "Pause" ? CmdKind::Pause : op == "Resume" ? CmdKind::Resume : CmdKind::Abort;
    if (c.kind == CmdKind::Abort) c.text = "cancelled by SiLA 2 client " + call.context().peer();
    const std::string f = feature;
    return submit(call, std::move(c), [this, f, op](Call& k, const Event& e) {  // in onEvent, mu held
      if (!e.ok && !(op == "CancelAll" && e.error.code == control::code::kNotRunning))
        return k.finish(definedError(f, f == kPause ? "InvalidCommandState" : "OperationNotSupported", e.error.message));
      if (op == "CancelCommand") return k.reply(cancelc::CancelCommand_Responses());
      if (op == "CancelAll") return k.reply(cancelc::CancelAll_Responses());
      // The loop's status snapshot follows its reply at the end of the tick: a Get_Paused right
      // after the answer must already see what the answer says.
      status["state"] = op == "Pause" ? "paused" : "running";
      if (op == "Pause") return k.reply(pausec::Pause_Responses());
      k.reply(pausec::Resume_Responses());
    });
  }

  if (feature == kRunner || feature == kActionsFeature) {
    if (feature == kRunner && op == "Get_InvokableFunctions") {
      runner::Get_InvokableFunctions_Responses r;
      std::lock_guard<std::mutex> g(mu);
      if (program) {
        const vm::Program& p = *program;
        for (uint32_t i = 0; i < p.functions.size(); ++i) {
          const auto& f = p.functions[i];
          if (!f || f->name.rfind("__", 0) == 0) continue;
          auto* s = r.add_invokablefunctions();
          *s->mutable_name() = str(f->name);
          for (const auto& pi : f->params) *s->add_parameters() = str(pi.name + ": " + vm::argKindName(pi.kind));
          lang::Summary sum = lang::summarize(p, i);
          for (auto [a, v] : sum.requires_) *s->add_requirements() = str(p.attributes[a].name + "=" + p.attributes[a].values[v]);
          for (auto [a, set] : sum.changes) {
            std::string values;
            for (std::size_t v = 0; v < p.attributes[a].values.size(); ++v)
              if (set & (1ull << v)) values += (values.empty() ? "" : "|") + p.attributes[a].values[v];
            if (set & lang::kUnknownBit) values += values.empty() ? "unknown" : "|unknown";
            *s->add_changes() = str(p.attributes[a].name + "=" + values);
          }
        }
      }
      return call.reply(r);
    }
    for (const char* suffix : {"_Info", "_Intermediate", "_Result"})
      if (op.size() > std::strlen(suffix) && op.ends_with(suffix)) return observe(call, feature, op);
    if (feature == kRunner) {
      if (op != "RunFunction") return unimplemented();
      runner::RunFunction_Parameters p;
      if (!call.parse(p)) return bad("RunFunction_Parameters");
      if (p.functionname().value().empty())
        return call.finish(validationError(qualifiedCommand(kRunner, "RunFunction") + "/Parameter/FunctionName", "name the function to run (see InvokableFunctions)"));
      if (!needLock()) return;
      std::vector<std::string> args;
      for (const auto& a : p.arguments()) args.push_back(a.value());
      return startRun(call, kRunner, p.functionname().value(), std::move(args));
    }
    // A Table II action: its parameters are Strings at the field numbers of their positions.
    std::size_t params = 0;
    {
      std::lock_guard<std::mutex> g(mu);
      auto it = std::find_if(actions.commands.begin(), actions.commands.end(), [&](const ActionCommand& a) { return a.name == op; });
      if (it == actions.commands.end()) return unimplemented();
      params = it->params.size();
    }
    google::protobuf::UnknownFieldSet fields;
    const std::string bytes = call.requestBytes();
    if (!fields.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return bad(op.c_str());
    std::vector<std::string> args(params);
    for (int i = 0; i < fields.field_count(); ++i) {
      const auto& f = fields.field(i);
      fw::String s;
      if (f.number() < 1 || static_cast<std::size_t>(f.number()) > params || f.type() != google::protobuf::UnknownField::TYPE_LENGTH_DELIMITED ||
          !s.ParseFromString(f.length_delimited()))
        return bad((op + "_Parameters").c_str());
      args[f.number() - 1] = s.value();
    }
    if (!needLock()) return;
    return startRun(call, kActionsFeature, op, std::move(args));
  }
  unimplemented();
}

// Starts an observable command: the confirmation (its UUID) once the loop accepted the function,
// or the refusal as the feature's defined execution error.
void SilaServer::Impl::startRun(Call& call, const std::string& feature, const std::string& function, std::vector<std::string> args) {
  const std::string uuid = randomUuid();
  Command c;
  c.kind = CmdKind::Invoke;
  c.function = function;
  c.args = std::move(args);
  const uint64_t ticket = engine.newTicket();
  c.ticket = ticket;
  c.who = "SiLA 2 client " + call.context().peer();
  {
    std::lock_guard<std::mutex> g(mu);
    Execution& x = executions[uuid];
    x.feature = feature;
    x.function = function;
    x.ticket = ticket;
    byTicket[ticket] = uuid;
    const std::string prefix = feature == kRunner ? qualifiedCommand(kRunner, "RunFunction") + "/Parameter/" : qualifiedCommand(kActionsFeature, function) + "/Parameter/";
    pending[ticket] = {&call, [this, uuid, feature, prefix](Call& k, const Event& e) {
                         if (!e.ok) {  // refused before it started: no execution to observe
                           byTicket.erase(executions[uuid].ticket);
                           executions.erase(uuid);
                           return k.finish(runError(feature, prefix, e.error.code, e.error.message, e.error.data));
                         }
                         fw::CommandConfirmation conf;
                         conf.mutable_commandexecutionuuid()->set_value(uuid);
                         *conf.mutable_lifetimeofexecution() = duration(std::chrono::duration<double>(kExecutionLifetime).count());
                         k.reply(conf);
                       }};
  }
  if (!engine.submit(std::move(c))) {
    std::lock_guard<std::mutex> g(mu);
    pending.erase(ticket);
    executions.erase(uuid);
    call.finish(undefinedError("overloaded: the runtime loop's command queue is full; retry"));
  }
}

fw::ExecutionInfo SilaServer::Impl::info(const Execution& x) const {
  fw::ExecutionInfo i;
  i.set_commandstatus(x.state);
  i.mutable_progressinfo()->set_value(x.fraction);
  if (x.remaining >= 0) *i.mutable_estimatedremainingtime() = duration(x.remaining);
  return i;
}

void SilaServer::Impl::writeInfo(Call& c, const Execution& x) {
  c.write(info(x));
  if (x.state == fw::ExecutionInfo::finishedSuccessfully || x.state == fw::ExecutionInfo::finishedWithError) c.finish(grpc::Status::OK);
}

void SilaServer::Impl::writeIntermediate(Call& c, const Execution& x) {
  if (x.state == fw::ExecutionInfo::finishedSuccessfully || x.state == fw::ExecutionInfo::finishedWithError) return c.finish(grpc::Status::OK);
  if (x.progress.is_null()) return;
  runner::RunFunction_IntermediateResponses r;
  r.mutable_step()->set_value(x.progress.value("step", 0));
  r.mutable_steps()->set_value(x.progress.value("steps", 0));
  *r.mutable_action() = str(x.progress.value("action", ""));
  r.mutable_progress()->set_value(x.fraction);
  r.mutable_remainingtime()->set_value(x.remaining);
  c.write(r);
}

void SilaServer::Impl::finishResult(Call& c, const Execution& x) {
  if (x.state == fw::ExecutionInfo::finishedSuccessfully) {
    runner::RunFunction_Responses r;  // LabActions' responses have the same shape
    r.mutable_execution()->set_value(x.id);
    *r.mutable_status() = str("finished");
    return c.reply(r);
  }
  const std::string prefix = qualifiedCommand(x.feature.c_str(), x.function) + "/Parameter/";
  c.finish(runError(x.feature, prefix, x.error.value("code", control::code::kExecutionFailed), x.error.value("message", std::string("the execution failed")),
                    x.error.value("data", json())));
}

// _Info, _Intermediate (streams) and _Result of an observable command.
void SilaServer::Impl::observe(Call& call, const std::string& feature, const std::string& op) {
  fw::CommandExecutionUUID id;
  if (!call.parse(id)) return call.finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "cannot parse the CommandExecutionUUID message"));
  std::lock_guard<std::mutex> g(mu);
  auto it = executions.find(id.value());
  if (it == executions.end() || it->second.feature != feature)
    return call.finish(frameworkError(Framework::InvalidExecutionUuid, "no execution '" + id.value() + "' of " + feature + " on this server"));
  Execution& x = it->second;
  const bool ended = x.state == fw::ExecutionInfo::finishedSuccessfully || x.state == fw::ExecutionInfo::finishedWithError;
  if (op.ends_with("_Info")) {
    writeInfo(call, x);
    if (!ended) x.info.insert(&call);
  } else if (op.ends_with("_Intermediate")) {
    if (feature != kRunner) return call.finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "the actions have no intermediate responses"));
    writeIntermediate(call, x);
    if (!ended) x.intermediate.insert(&call);
  } else if (ended) {
    finishResult(call, x);
  } else {
    call.finish(frameworkError(Framework::ExecutionNotFinished, "execution '" + id.value() + "' has not finished; follow it with " + op.substr(0, op.size() - 7) + "_Info"));
  }
}

// ---- the loop's events (this server's thread) ---------------------------------------------------

void SilaServer::Impl::drain() {
  const int fd = engine.eventFd(channel);
  while (!quit.load(std::memory_order_acquire)) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) > 0) {
      uint64_t n;
      (void)!::read(fd, &n, sizeof n);
    }
    for (Event e; engine.poll(channel, e);) onEvent(e);
    sweep();
  }
}

void SilaServer::Impl::publishStatus(const json& old) {
  if (old.value("attributes", json::object()) != status.value("attributes", json::object())) {
    smach::Subscribe_Attributes_Responses r;
    for (auto& [k, v] : status["attributes"].items()) {
      auto* a = r.add_attributes();
      *a->mutable_attribute() = str(k);
      *a->mutable_value() = str(v.is_string() ? v.get<std::string>() : v.dump());
    }
    for (Call* c : attributeSubs) c->write(r);
  }
  if (old.value("estop", false) != status.value("estop", false)) {
    smach::Subscribe_EmergencyStopLatched_Responses r;
    r.mutable_emergencystoplatched()->set_value(status.value("estop", false));
    for (Call* c : estopSubs) c->write(r);
  }
}

void SilaServer::Impl::onEvent(Event& e) {
  std::lock_guard<std::mutex> g(mu);
  switch (e.kind) {
    case EvKind::Reply: {
      auto it = pending.find(e.ticket);
      if (it == pending.end()) return;  // another transport's
      Pending p = std::move(it->second);
      pending.erase(it);
      if (p.call) p.done(*p.call, e);
      else if (!e.ok) {
        if (auto u = byTicket.find(e.ticket); u != byTicket.end()) executions.erase(u->second);
      }
      return;
    }
    case EvKind::Status: {
      json old = std::move(status);
      status = std::move(e.body);
      publishStatus(old);
      return;
    }
    case EvKind::Program:
      program = e.program;
      actions = program ? makeActionsFeature(*program) : ActionsFeature{};
      return;
    case EvKind::Progress: {
      const json& p = e.body.value("progress", json());
      if (!p.is_object()) return;
      auto u = byId.find(p.value("execution", int64_t{0}));
      if (u == byId.end()) return;
      Execution& x = executions[u->second];
      x.progress = p;
      x.fraction = p.value("fraction", 0.0);
      x.remaining = p.contains("remaining_s") && p["remaining_s"].is_number() ? p["remaining_s"].get<double>() : -1;
      for (Call* c : x.info) writeInfo(*c, x);
      for (Call* c : x.intermediate) writeIntermediate(*c, x);
      return;
    }
    case EvKind::Execution: {
      auto u = byTicket.find(e.ticket);
      if (!e.ticket || u == byTicket.end()) return;  // not started over SiLA
      auto xi = executions.find(u->second);
      if (xi == executions.end()) return;
      Execution& x = xi->second;
      x.id = e.body.value("execution", int64_t{0});
      byId[x.id] = u->second;
      const std::string st = e.body.value("status", "");
      if (st == "running" || st == "paused") {
        x.state = fw::ExecutionInfo::running;
      } else {
        x.state = st == "finished" ? fw::ExecutionInfo::finishedSuccessfully : fw::ExecutionInfo::finishedWithError;
        x.error = e.body.value("error", json());
        if (x.state == fw::ExecutionInfo::finishedSuccessfully) x.fraction = 1, x.remaining = 0;
        x.ended = Clock::now();
      }
      for (Call* c : std::set<Call*>(x.info)) writeInfo(*c, x);
      for (Call* c : std::set<Call*>(x.intermediate)) writeIntermediate(*c, x);
      if (x.ended != Clock::time_point{}) x.info.clear(), x.intermediate.clear();  // their streams are finished
      return;
    }
    case EvKind::Notice:
      return;
  }
}

// Executions that ended longer ago than their lifetime are forgotten.
void SilaServer::Impl::sweep() {
  std::lock_guard<std::mutex> g(mu);
  const auto now = Clock::now();
  for (auto it = executions.begin(); it != executions.end();) {
    if (it->second.ended != Clock::time_point{} && now - it->second.ended > kExecutionLifetime) {
      byTicket.erase(it->second.ticket);
      byId.erase(it->second.id);
      it = executions.erase(it);
    } else {
      ++it;
    }
  }
}

// ---- SilaServer -------------------------------------------------------------------------------

SilaServer::SilaServer(SilaOptions options, control::Engine& engine) : impl_(std::make_unique<Impl>(std::move(options), engine)) {}
SilaServer::~SilaServer() { stop(); }

bool SilaServer::start(std::string& why) {
  Impl& s = *impl_;
  if (!loadOrCreateIdentity(s.options.identityFile, s.options.serverName, s.identity, why)) return false;
  if (!s.options.plain && (s.options.certPem.empty() || s.options.keyPem.empty())) {
    why = "SiLA 2 over TLS needs a certificate and its key (PEM); an insecure channel only with --plain";
    return false;
  }
  s.channel = s.engine.openChannel();
  if (s.channel < 0) {
    why = "the runtime loop has no event channel left for the SiLA 2 server";
    return false;
  }
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (s.options.plain) {
    creds = grpc::InsecureServerCredentials();
  } else {
    grpc::SslServerCredentialsOptions tls;
    tls.pem_key_cert_pairs.push_back({s.options.keyPem, s.options.certPem});
    creds = grpc::SslServerCredentials(tls);
  }
  grpc::ServerBuilder builder;
  const std::string host = s.options.address.find(':') != std::string::npos ? "[" + s.options.address + "]" : s.options.address;
  builder.AddListeningPort(host + ":" + std::to_string(s.options.port), creds, &s.boundPort);
  builder.RegisterCallbackGenericService(&s);
  s.server = builder.BuildAndStart();
  if (!s.server || s.boundPort == 0) {
    why = "cannot serve SiLA 2 on " + s.options.address + ":" + std::to_string(s.options.port) + " (address in use, or a bad address or certificate)";
    s.server.reset();
    return false;
  }
  if (s.options.plain) s.log("WARNING: SiLA 2 over an insecure channel on " + s.options.address + ":" + std::to_string(s.boundPort) + " (--plain): everything is readable on the network");
  s.quit = false;
  s.events = std::thread([&s] { s.drain(); });
  return true;
}

void SilaServer::stop() {
  Impl& s = *impl_;
  if (s.server) {
    s.server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
    s.server->Wait();
    s.server.reset();
  }
  s.quit = true;
  if (s.events.joinable()) s.events.join();
}

uint16_t SilaServer::port() const { return static_cast<uint16_t>(impl_->boundPort); }
const std::string& SilaServer::serverUuid() const { return impl_->identity.uuid; }
const std::string& SilaServer::serverName() const { return impl_->identity.name; }

}  // namespace labseq::sila
