// libFuzzer harness for the server's wire protocol: the frame splitter and the JSON-RPC request
// parser with the typed parameter accessors. Built only with -DLABSEQ_FUZZ=ON (target in
// test/runtime/server/CMakeLists.txt). Properties: no crash, no hang, and a frame never exceeds the limit.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "runtime/server/protocol.hpp"

using namespace labseq::server;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const char* p = reinterpret_cast<const char*>(data);
  // 1. As a byte stream cut into arbitrary reads.
  FrameReader reader(4096);
  std::size_t off = 0, step = size ? (data[0] % 7) + 1 : 1;
  std::string msg;
  while (off < size) {
    std::size_t n = std::min(step, size - off);
    reader.feed(p + off, n);
    off += n;
    for (;;) {
      auto r = reader.next(msg);
      if (r != FrameReader::Result::Frame) break;
      if (msg.size() > 4096) std::abort();
      Request req;
      RpcError err;
      json id;
      if (parseRequest(msg, req, err, id)) {
        std::string s;
        double d;
        int64_t i;
        bool b;
        std::vector<std::string> v;
        (void)paramString(req.params, "function", s, err);
        (void)paramStrings(req.params, "args", v, err, false);
        (void)paramNumber(req.params, "timeout", d, err, false);
        (void)paramInt(req.params, "execution", i, err, false);
        (void)paramBool(req.params, "on", b, err, false);
        (void)makeResult(req.id, req.params);
      } else {
        (void)makeError(id, err);
      }
    }
  }
  // 2. The whole input as one message.
  Request req;
  RpcError err;
  json id;
  if (!parseRequest(std::string_view(p, size), req, err, id)) (void)makeError(id, err);
  return 0;
}
