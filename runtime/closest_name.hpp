#pragma once
// "did you mean": the known name nearest to a misspelt one, for the host's refusals.
#include <string>
#include <string_view>
#include <vector>

namespace labseq {

// The closest name within an edit distance of a third of the name's length (at least 1, case
// counted as half an edit), or "" if none is that close.
std::string closestName(std::string_view name, const std::vector<std::string>& known);

}  // namespace labseq
