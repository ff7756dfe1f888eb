// SiLA 2 under load (issue 16): SampleManagement runs on the simulated lab at a 10 ms tick while
// `clients` SiLA clients (a channel each) follow its RunFunction_Intermediate stream and read a
// property (PauseController.Paused) at `hz` each. Prints the read latency p50/p99, the intermediate
// responses received and the loop's motion ticks and deadline misses (goal 0). Then, in the same
// run, the round trip of two non-observable calls over SiLA 2 beside the same call over JSON-RPC:
// InvokableFunctions / functions.list (answered by the transport) and ResetEmergencyStop /
// estop.reset (through the loop's command ring).
//   bench_sila [clients=50] [hz=20] [seconds=10] [speed=20] [calls=2000]
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "EmergencyStopController.grpc.pb.h"
#include "FunctionRunner.grpc.pb.h"
#include "LockController.grpc.pb.h"
#include "PauseController.grpc.pb.h"
#include "devices/lab/sim_robot.hpp"
#include "runtime/sila/proto_packages.hpp"
#include "runtime/sila/sila_server.hpp"
#include "test/runtime/server/fixture.hpp"

using namespace labseq;
using namespace labseq::sila::proto;  // fw, lockc, pausec, runner, estopc (runtime/sila/proto_packages.hpp)
using Clock = std::chrono::steady_clock;

namespace {
constexpr const char* kLockKey = "sila-org.silastandard-core-lockcontroller-v1-metadata-lockidentifier-bin";

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

void withLock(grpc::ClientContext& c) {
  lockc::Metadata_LockIdentifier m;
  m.mutable_lockidentifier()->set_value("bench");
  c.AddMetadata(kLockKey, m.SerializeAsString());
}

std::shared_ptr<grpc::Channel> channelTo(uint16_t port) {
  grpc::ChannelArguments args;
  args.SetInt("grpc.use_local_subchannel_pool", 1);  // a connection of its own per client
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials(), args);
}

int fail(const std::string& why) {
  std::fprintf(stderr, "bench_sila: %s\n", why.c_str());
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  const int clients = argc > 1 ? std::atoi(argv[1]) : 50;
  const double hz = argc > 2 ? std::atof(argv[2]) : 20;
  const double seconds = argc > 3 ? std::atof(argv[3]) : 10;
  const double speed = argc > 4 ? std::atof(argv[4]) : 20;
  const int calls = argc > 5 ? std::atoi(argv[5]) : 2000;
  const double tick = 0.01;
  lab::LabOptions lo;
  lo.chunk = tick * speed;
  lab::SimRobot robot(lo);
  const std::string dir = test::tmpDir("bench_sila");
  control::EngineOptions eo;
  eo.runtime.roots = {"scripts", "stdlib"};
  eo.runtime.journal = dir + "/journal";
  eo.runtime.createJournal = true;
  eo.tick = tick;
  eo.realtimePriority = 20;
  control::Engine engine(eo, robot.robot(), robot.robot());
  std::string why;
  if (!engine.open(why)) return fail(why);
  engine.start();
  server::ServerOptions so;
  so.port = 0;
  so.plain = true;
  so.token = server::randomToken();
  so.roots = eo.runtime.roots;
  so.log = [](const std::string&) {};
  server::Server rpc(so, engine, engine.builtins());
  if (!rpc.start(why)) return fail(why);
  sila::SilaOptions sio;
  sio.port = 0;
  sio.plain = true;
  sio.identityFile = dir + "/journal.sila";
  sio.log = [](const std::string&) {};
  sila::SilaServer silaSrv(sio, engine);
  if (!silaSrv.start(why)) return fail(why);

  auto main = channelTo(silaSrv.port());
  auto locks = lockc::LockController::NewStub(main);
  {
    grpc::ClientContext c;
    lockc::LockServer_Parameters p;
    p.mutable_lockidentifier()->set_value("bench");
    p.mutable_timeout()->set_value(0);
    lockc::LockServer_Responses r;
    if (auto st = locks->LockServer(&c, p, &r); !st.ok()) return fail("LockServer: " + st.error_message());
  }
  auto run = runner::FunctionRunner::NewStub(main);
  fw::CommandConfirmation conf;
  {
    grpc::ClientContext c;
    withLock(c);
    runner::RunFunction_Parameters p;
    p.mutable_functionname()->set_value("SampleManagement");
    if (auto st = run->RunFunction(&c, p, &conf); !st.ok()) return fail("RunFunction: " + st.error_message());
  }
  const auto s0 = engine.stats().motionTicks.load();
  const auto m0 = engine.stats().misses.load();

  std::atomic<bool> stop{false};
  std::atomic<uint64_t> intermediates{0}, readErrors{0};
  std::vector<std::vector<double>> latencies(clients);
  std::vector<std::unique_ptr<grpc::ClientContext>> streams(clients);
  std::vector<std::thread> threads;
  for (int i = 0; i < clients; ++i) {
    auto ch = channelTo(silaSrv.port());
    streams[i] = std::make_unique<grpc::ClientContext>();
    threads.emplace_back([&, i, ch] {  // the subscriber
      auto stub = runner::FunctionRunner::NewStub(ch);
      auto reader = stub->RunFunction_Intermediate(streams[i].get(), conf.commandexecutionuuid());
      for (runner::RunFunction_IntermediateResponses m; reader->Read(&m);) intermediates.fetch_add(1, std::memory_order_relaxed);
      (void)reader->Finish();
    });
    threads.emplace_back([&, i, ch] {  // the 20 Hz reader
      auto stub = pausec::PauseController::NewStub(ch);
      auto next = Clock::now();
      while (!stop.load()) {
        grpc::ClientContext c;
        pausec::Get_Paused_Responses r;
        const auto t0 = Clock::now();
        if (stub->Get_Paused(&c, pausec::Get_Paused_Parameters(), &r).ok()) latencies[i].push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        else readErrors.fetch_add(1);
        next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
        std::this_thread::sleep_until(next);
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  const auto motion = engine.stats().motionTicks.load() - s0;
  const auto misses = engine.stats().misses.load() - m0;
  for (auto& s : streams) s->TryCancel();
  for (auto& t : threads) t.join();
  std::vector<double> all;
  for (auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::printf("bench_sila: SampleManagement on the simulated lab, tick %.0f ms, %.0fx real time, %.1f s; %d SiLA clients each following "
              "RunFunction_Intermediate and reading Paused at %.0f Hz\n",
              tick * 1e3, speed, seconds, clients, hz);
  std::printf("  property reads: %zu answered, %llu errors, p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", all.size(),
              static_cast<unsigned long long>(readErrors.load()), quantile(all, 0.5) * 1e3, quantile(all, 0.99) * 1e3, quantile(all, 1.0) * 1e3);
  std::printf("  intermediate responses received: %llu (%.1f per client per s)\n", static_cast<unsigned long long>(intermediates.load()),
              static_cast<double>(intermediates.load()) / clients / seconds);
  std::printf("  loop (SCHED_FIFO %s): %llu motion ticks, %llu deadline misses (goal 0)\n", engine.realtime() ? "yes" : "no",
              static_cast<unsigned long long>(motion), static_cast<unsigned long long>(misses));

  // Round trips, one call at a time, SiLA beside JSON-RPC. The function is aborted first.
  {
    auto estop = estopc::EmergencyStopController::NewStub(main);
    grpc::ClientContext c;
    estopc::EmergencyStop_Parameters p;
    estopc::EmergencyStop_Responses r;
    (void)estop->EmergencyStop(&c, p, &r);
  }
  auto timeCalls = [&](const std::function<bool()>& f) {
    std::vector<double> t;
    for (int i = 0; i < calls; ++i) {
      const auto t0 = Clock::now();
      if (!f()) return std::vector<double>{};
      t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return t;
  };
  auto silaList = timeCalls([&] {
    grpc::ClientContext c;
    runner::Get_InvokableFunctions_Responses r;
    return run->Get_InvokableFunctions(&c, runner::Get_InvokableFunctions_Parameters(), &r).ok();
  });
  auto estops = estopc::EmergencyStopController::NewStub(main);
  auto silaReset = timeCalls([&] {
    grpc::ClientContext c;
    withLock(c);
    estopc::ResetEmergencyStop_Responses r;
    return estops->ResetEmergencyStop(&c, estopc::ResetEmergencyStop_Parameters(), &r).ok();
  });
  {
    grpc::ClientContext c;
    lockc::UnlockServer_Parameters p;
    p.mutable_lockidentifier()->set_value("bench");
    lockc::UnlockServer_Responses r;
    (void)locks->UnlockServer(&c, p, &r);
  }
  server::Client client;
  if (!client.connect("127.0.0.1", rpc.port(), why) || !client.login(so.token, why, true)) return fail("JSON-RPC: " + why);
  auto rpcList = timeCalls([&] { return test::errorCode(test::call(client, "functions.list")) == 0; });
  auto rpcReset = timeCalls([&] { return test::errorCode(test::call(client, "estop.reset")) == 0; });
  auto row = [](const char* what, const std::vector<double>& t) {
    if (t.empty()) std::printf("  %-44s failed\n", what);
    else std::printf("  %-44s p50 %.3f ms  p99 %.3f ms\n", what, quantile(t, 0.5) * 1e3, quantile(t, 0.99) * 1e3);
  };
  std::printf("  round trips, %d calls each, one at a time:\n", calls);
  row("SiLA 2 FunctionRunner.Get_InvokableFunctions", silaList);
  row("JSON-RPC functions.list", rpcList);
  row("SiLA 2 ResetEmergencyStop (through the loop)", silaReset);
  row("JSON-RPC estop.reset (through the loop)", rpcReset);
  silaSrv.stop();
  rpc.stop();
  engine.stop();
  return misses == 0 ? 0 : 2;
}
