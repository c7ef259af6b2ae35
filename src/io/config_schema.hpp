#pragma once
// The solve config's schema (a contract): every section and key a config may hold,
// with its kind, and the pairs of keys of which exactly one is given. Internal to src/io:
// the decoder and the `--set` path parser check against it.
#include <string>
#include <utility>
#include <vector>

namespace roeopt {

enum class value_kind { number, integer, number_list, word, boolean, map };

struct key_spec {
  const char* name;
  value_kind kind;
};

struct section_spec {
  const char* name;
  bool required;
  std::vector<key_spec> keys;
  bool scalar = false;  // a top-level scalar (`model: j2`), not a map of keys
};

// Every section, in the order of the contract.
const std::vector<section_spec>& schema();
// Keys of which exactly one must be given; setting one by override drops the other.
const std::vector<std::pair<std::string, std::string>>& exclusive_pairs();

const section_spec* find_section(const std::string& name);  // nullptr if none
const key_spec* find_key(const section_spec& section, const std::string& name);
std::vector<std::string> section_names();
std::vector<std::string> key_names(const section_spec& section);

// "section.name" for a key of some section (a key put in the wrong section is worth
// pointing at: unknown_key_rule's `elsewhere`), else "".
std::string section_of_key(const std::string& name);

}  // namespace roeopt
