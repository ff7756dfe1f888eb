// Temp directories and file helpers for the state tests.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test/runtime/state/raw_journal.hpp"
#include "runtime/state/state_machine.hpp"

namespace labseq::state::testing {

// A fresh directory under the build tree's disk (not tmpfs), removed at scope exit.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("LABSEQ_TEST_TMPDIR");
    std::string templ = std::string(base ? base : LABSEQ_STATE_TEST_TMP) + "/state-XXXXXX";
    std::filesystem::create_directories(std::filesystem::path(templ).parent_path());
    path_ = ::mkdtemp(templ.data());
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// The live state of a StateMachine, by name, in the RawState form.
inline RawState stateByName(const StateMachine& sm) {
  RawState out;
  for (std::size_t i = 0; i < sm.schema().size(); ++i) {
    const auto a = static_cast<AttrIndex>(i);
    const Value v = sm.value(a);
    out[sm.schema().attribute(a).name] =
        v == kUnknown ? std::nullopt : std::optional<std::string>(sm.schema().valueName(a, v));
  }
  return out;
}

inline RawState initialByName(const Schema& schema) {
  RawState out;
  for (const auto& a : schema.attributes()) out[a.name] = a.domain[a.initial];
  return out;
}

}  // namespace labseq::state::testing
