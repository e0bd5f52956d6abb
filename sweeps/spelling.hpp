#pragma once
// "Did you mean" for misspelt names (sweep-file keys, CLI flags).
#include <cstddef>
#include <string>
#include <vector>

namespace granular::sweeps {

// Levenshtein edit distance (insertions, deletions, substitutions all cost 1).
std::size_t edit_distance(const std::string& a, const std::string& b);

// The candidate closest to `word` if it is within `max_distance` edits (and not `word` itself),
// else "". Ties go to the first candidate.
std::string closest_name(const std::string& word, const std::vector<std::string>& candidates,
                         std::size_t max_distance = 2);

}  // namespace granular::sweeps
