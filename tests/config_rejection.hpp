// Configs written as a base text with one edit, and the check that a refusal names the
// file, the line, the key and the rule (config_error's "FILE:LINE: key 'K': RULE").
#pragma once

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "io/case_config.hpp"

namespace roeopt::test {

// `text` with the first occurrence of `from` replaced by `to` (which must occur).
inline std::string replaced_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return text;
}

inline case_config parsed_config(const std::string& text, const std::string& file) {
  return config_document::parse(text, file).resolve();
}

// The rejection of `text` (read as `file`): the message names the file, the line, the key
// (when one is given) and contains `rule_part`.
inline void require_config_rejected(const std::string& text, const std::string& file, int line, const std::string& key,
                                    const std::string& rule_part) {
  try {
    parsed_config(text, file);
    FAIL("accepted:\n" << text);
  } catch (const config_error& error) {
    INFO(error.what());
    CHECK(error.file() == file);
    CHECK(error.line() == line);
    CHECK(error.key() == key);
    CHECK_THAT(error.rule(), Catch::Contains(rule_part));
    const std::string what = error.what();
    CHECK_THAT(what, Catch::StartsWith(file + ":" + std::to_string(line) + ": "));
    if (!key.empty()) CHECK_THAT(what, Catch::Contains("key '" + key + "'"));
  }
}

// The rejection of the config file `path` under `overrides` (--set key=value): the
// message names `key` and contains `rule_part`.
inline void require_overrides_rejected(const std::string& path, const std::vector<std::string>& overrides,
                                       const std::string& key, const std::string& rule_part) {
  try {
    load_case_config(path, overrides);
    FAIL("accepted");
  } catch (const config_error& error) {
    INFO(error.what());
    CHECK(error.key() == key);
    CHECK(std::string(error.what()).find(rule_part) != std::string::npos);
  }
}

}  // namespace roeopt::test
