#pragma once
// The one way the config and sweep-file readers decode YAML (src/io only: yaml-cpp stays
// here): yaml-cpp's parse with its errors as config_error, the line of a node, and
// yaml_reader, which raises every decoding error as config_error("FILE:LINE: key 'K':
// RULE") and decodes maps and scalars strictly, in one wording for configs and sweep files.
#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "io/case_config.hpp"

namespace roeopt {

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

// The rule for a key `name` that is not among `candidates` in WHERE ("the config",
// "'deputy'"): "unknown key in WHERE; did you mean 'X'?" with the closest candidate, else
// `elsewhere` if given (a key of another map the name belongs to: "did you mean
// 'solver.X'?"), else the list of valid keys.
std::string unknown_key_rule(const std::string& name, const std::vector<std::string>& candidates,
                             const std::string& where, const std::string& elsewhere = "");

class yaml_reader {
 public:
  // `document`: what the top-level map is called in errors ("the config", "the sweep
  // file"). `overridden`: key paths whose values came from `--set`; an error about one of
  // them (or inside one) cites "--set", line 0, instead of the file.
  yaml_reader(std::string source_name, std::string document,
              const std::map<std::string, std::string>* overridden = nullptr)
      : m_source(std::move(source_name)), m_document(std::move(document)), m_overridden(overridden) {}

  // config_error(file, line of `at`, key, rule), or ("--set", 0, key, rule) for an overridden key.
  [[noreturn]] void fail(const std::string& key, const YAML::Node& at, const std::string& rule) const;
  // The same at a line of the file (0: none) rather than at a node.
  [[noreturn]] void fail_at_line(const std::string& key, int line, const std::string& rule) const;
  // The entries of `map` at `path` ("" for the top level): a map whose keys are plain
  // names among `allowed`, none given twice. `elsewhere`, if given, names the map an
  // unknown key belongs to (see unknown_key_rule), or "".
  std::map<std::string, yaml_entry> entries(const YAML::Node& map, const std::string& path,
                                            const std::vector<std::string>& allowed,
                                            std::string (*elsewhere)(const std::string& name) = nullptr) const;

  // The scalars (`key` names the value in errors; `at`: where a value that is no scalar
  // at all is pointed at, as the key of an empty value, whose own mark is the next
  // token's). A number: finite, not quoted. An integer: written as one (no "2.0", "1e3").
  double number(const YAML::Node& value, const YAML::Node& at, const std::string& key) const;
  long long integer(const YAML::Node& value, const YAML::Node& at, const std::string& key) const;

 private:
  // The origin of the override that set `key` (or a key containing it), or nullptr.
  const std::string* override_origin(const std::string& key) const;

  std::string m_source;
  std::string m_document;
  const std::map<std::string, std::string>* m_overridden;
};

}  // namespace roeopt
