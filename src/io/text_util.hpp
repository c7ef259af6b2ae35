#pragma once
// Small text helpers shared by the config and sweep readers and the result writers.
#include <string>
#include <vector>

namespace roeopt {

// Case-insensitive Levenshtein distance.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidate a typo most likely meant: within a few edits (max(2, length/3)) or
// one the word is a prefix of ("thrust" for "thrust_N"); "" if none is close.
std::string closest_name(const std::string& word, const std::vector<std::string>& candidates);
// "a, b, c".
std::string join(const std::vector<std::string>& words);
// %.<digits>g.
std::string format_significant(double value, int digits);
// The shortest decimal form (%.15g to %.17g) that reads back as the same double.
std::string format_round_trip(double value);
// Now, as "YYYY-MM-DDTHH:MM:SSZ".
std::string utc_timestamp();
// Writes `text` to `path` whole or not at all: a temporary file beside it, synced, then
// renamed onto it. Throws std::runtime_error naming the path and the reason.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace roeopt
