#pragma once
// The paper's Table II as the test's own data (not read from the scripts), and a brute-force
// concrete simulation of it: the oracle the checker and the runtime are compared against.
#include <map>
#include <string>
#include <vector>

namespace table2 {

struct Action {
  std::string name;
  std::vector<std::pair<std::string, std::string>> requires_, changes;
};

const std::vector<Action>& actions();             // the 21 distinct actions
const std::vector<std::string>& sequence();      // the 25 calls
const std::map<std::string, std::string>& initial();
bool isReasonability(const std::string& attribute);

// 1-based index of the first call whose REQUIRES fail on the concrete state (0: none fails);
// `attribute` gets the first failing attribute.
std::size_t firstFailure(const std::vector<std::string>& calls, std::string* attribute = nullptr);

// The Table II sequence and every mutation: each single deletion, adjacent swap, substitution and
// insertion of any action at any position, plus `extraPairs` seeded double insertions.
std::vector<std::vector<std::string>> mutations(std::size_t extraPairs);

}  // namespace table2
