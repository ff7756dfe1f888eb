#pragma once
// A fresh folder per test case under the build tree's tmp/sila (LABSEQ_SILA_TEST_TMP).

#include <cstdlib>
#include <filesystem>
#include <string>

namespace labseq::sila::test {

inline std::filesystem::path freshDir() {
  std::string pattern = std::string(LABSEQ_SILA_TEST_TMP) + "/caseXXXXXX";
  char* made = ::mkdtemp(pattern.data());
  return made ? std::filesystem::path(made) : std::filesystem::path();
}

}  // namespace labseq::sila::test
