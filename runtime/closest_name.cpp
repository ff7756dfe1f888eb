#include "runtime/closest_name.hpp"

#include <algorithm>
#include <cctype>

namespace labseq {

namespace {

// Levenshtein distance in half edits: a change of case alone costs 1, any other edit 2.
std::size_t distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = 2 * j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = 2 * i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const char x = a[i - 1], y = b[j - 1];
      const std::size_t sub = x == y ? 0 : std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y)) ? 1 : 2;
      row[j] = std::min({row[j] + 2, row[j - 1] + 2, diag + sub});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closestName(std::string_view name, const std::vector<std::string>& known) {
  const std::size_t limit = 2 * std::max<std::size_t>(1, name.size() / 3);
  std::string best;
  std::size_t bestDistance = limit + 1;
  for (const std::string& k : known) {
    const std::size_t d = distance(name, k);
    if (d < bestDistance) {
      bestDistance = d;
      best = k;
    }
  }
  return best;
}

}  // namespace labseq
