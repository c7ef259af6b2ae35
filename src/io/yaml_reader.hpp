#pragma once
// The one way the config and sweep-file readers decode YAML (src/io only: yaml-cpp stays
// here): yaml-cpp's parse with its errors as config_error, the line of a node, and
// yaml_reader, which raises every decoding error as config_error("FILE:LINE: key 'K':
// RULE") and reads the entries of a map strictly. Each reader words its own rules.
#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "io/case_config.hpp"

namespace roeopt {

// The file name errors cite for values that came from `--set` overrides.
inline constexpr const char* override_source = "--set";

// The 1-based line of a YAML node, or 0 where it has none (an undefined node, or one
// built in memory): what every config error names.
inline int line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

// The tree of `text`, after check_yaml_text; a YAML syntax error is a config_error naming
// `source_name` and the line.
YAML::Node load_yaml(const std::string& text, const std::string& source_name);

// How a bad value is quoted: "nothing", "a list", "a map", the string "x" (quoted in the
// file), or the scalar as written.
std::string describe(const YAML::Node& node);

// The scalar as a double, or nothing where yaml-cpp cannot read it as one.
std::optional<double> scalar_double(const YAML::Node& node);

// A map entry: its key node (for the line) and its value.
struct yaml_entry {
  YAML::Node key, value;
};

// The rules a reader states for the checks of yaml_reader::entries (the file, line and
// key are yaml_reader's).
struct map_wording {
  // `name` is not among the `allowed` keys of the map at `path` ("" at the top level).
  std::string (*unknown)(const std::string& name, const std::vector<std::string>& allowed, const std::string& path);
  // A key given again, first at line `first_line`.
  std::string (*twice)(int first_line);
};

class yaml_reader {
 public:
  // `overridden`: key paths whose values came from `--set`; an error about one of them
  // (or inside one) cites "--set", line 0, instead of the file.
  explicit yaml_reader(std::string source_name, const std::set<std::string>* overridden = nullptr)
      : m_source(std::move(source_name)), m_overridden(overridden) {}

  // config_error(file, line of `at`, key, rule), or ("--set", 0, key, rule) for an overridden key.
  [[noreturn]] void fail(const std::string& key, const YAML::Node& at, const std::string& rule) const;
  // The same at a line of the file (0: none) rather than at a node.
  [[noreturn]] void fail_at_line(const std::string& key, int line, const std::string& rule) const;
  // The entries of `map` (a map node) at `path`: each key a plain name among `allowed`,
  // none given twice.
  std::map<std::string, yaml_entry> entries(const YAML::Node& map, const std::string& path,
                                            const std::vector<std::string>& allowed, const map_wording& wording) const;

 private:
  bool is_overridden(const std::string& key) const;

  std::string m_source;
  const std::set<std::string>* m_overridden;
};

}  // namespace roeopt
