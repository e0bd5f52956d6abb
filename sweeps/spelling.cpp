#include "sweeps/spelling.hpp"

#include <algorithm>

namespace granular::sweeps {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // One row of the dynamic-programming table: row[j] = distance(a[0..i), b[0..j)).
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string closest_name(const std::string& word, const std::vector<std::string>& candidates,
                         std::size_t max_distance) {
  // Fewest edits first; among equals the one sharing the longest prefix ("mu" -> "mu_p", not "S").
  auto shared_prefix = [&word](const std::string& candidate) {
    std::size_t n = 0;
    while (n < word.size() && n < candidate.size() && word[n] == candidate[n]) ++n;
    return n;
  };
  std::string best;
  std::size_t best_distance = max_distance + 1, best_prefix = 0;
  for (const auto& candidate : candidates) {
    std::size_t distance = edit_distance(word, candidate);
    if (distance == 0 || distance > best_distance) continue;
    std::size_t prefix = shared_prefix(candidate);
    if (distance < best_distance || prefix > best_prefix)
      best_distance = distance, best_prefix = prefix, best = candidate;
  }
  return best;
}

}  // namespace granular::sweeps
