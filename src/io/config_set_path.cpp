// `--set key.path=value`: the key path parsed and checked against the schema, and the
// value put into (a private copy of) the parsed document.
#include "io/case_config.hpp"
#include "io/config_decoder.hpp"
#include "io/config_schema.hpp"
#include "io/yaml_reader.hpp"

#include <charconv>
#include <optional>

namespace roeopt {

namespace {

// One path segment of "section.key[3]", or "section.key.subkey" for a key that is a map
// (`operations.duty_cycle.max_on_s`; the decoder checks the subkey).
struct key_path {
  std::string section, key, subkey;
  std::optional<std::size_t> index;
  std::string text() const {
    std::string out = section;
    if (!key.empty()) out.append(".").append(key);
    if (!subkey.empty()) out.append(".").append(subkey);
    if (index) out.append("[").append(std::to_string(*index)).append("]");
    return out;
  }
};

// "maneuver.roe_final_m[1]" -> {maneuver, roe_final_m, 1}, checked against the schema.
key_path parse_key_path(const std::string& text, const std::string& origin) {
  auto bad = [&](const std::string& rule) -> key_path { throw config_error(origin, 0, text, rule); };
  key_path out;
  std::string rest = text;
  const auto bracket = rest.find('[');
  if (bracket != std::string::npos) {
    const auto close = rest.find(']', bracket);
    if (close == std::string::npos || close + 1 != rest.size()) return bad("malformed index (expected name[N])");
    const std::string digits = rest.substr(bracket + 1, close - bracket - 1);
    std::size_t index = 0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
    if (digits.empty() || error != std::errc() || end != digits.data() + digits.size())
      return bad("malformed index '" + digits + "' (expected a non-negative integer)");
    out.index = index;
    rest = rest.substr(0, bracket);
  }
  const auto dot = rest.find('.');
  if (dot == std::string::npos) {
    const section_spec* scalar = find_section(rest);
    if (scalar && scalar->scalar && !out.index) {
      out.section = rest;
      return out;
    }
    return bad("expected section.key (e.g. deputy.thrust_N)");
  }
  out.section = rest.substr(0, dot);
  out.key = rest.substr(dot + 1);
  if (const auto sub = out.key.find('.'); sub != std::string::npos) {
    out.subkey = out.key.substr(sub + 1);
    out.key = out.key.substr(0, sub);
    if (out.subkey.empty() || out.subkey.find('.') != std::string::npos)
      return bad("expected section.key or section.key.subkey");
  }
  const section_spec* section = find_section(out.section);
  if (!section) return bad(unknown_key_rule(out.section, section_names(), "the config", section_of_key(out.section)));
  const key_spec* key = find_key(*section, out.key);
  if (!key)
    return bad(unknown_key_rule(out.key, key_names(*section), "'" + out.section + "'", section_of_key(out.key)));
  if (out.index && key->kind != value_kind::number_list) return bad("not a list: no index allowed");
  if (!out.subkey.empty() && (key->kind != value_kind::map || out.index))
    return bad("'" + out.section + "." + out.key + "' is not a map: no subkey allowed");
  return out;
}

// The value of an override as YAML; throws config_error for an empty or malformed one.
YAML::Node override_value(const std::string& key_path_text, const std::string& value_yaml, const std::string& origin) {
  check_yaml_text(value_yaml, origin);
  YAML::Node value;
  try {
    value = YAML::Load(value_yaml);
  } catch (const YAML::Exception& error) {
    throw config_error(origin, 0, key_path_text, "malformed value '" + value_yaml + "': " + error.msg);
  }
  if (!value.IsDefined() || value.IsNull())
    throw config_error(origin, 0, key_path_text, "empty value (expected key.path=value)");
  return value;
}

// Puts `value` at `path` (a key of `section`, a map node of the root).
void set_in_section(YAML::Node& section, const key_path& path, const std::string& key_path_text,
                    const YAML::Node& value, const std::string& origin) {
  if (path.index) {
    YAML::Node list = section[path.key];
    if (!list.IsDefined() || !list.IsSequence())
      throw config_error(origin, 0, key_path_text, "no list '" + path.section + "." + path.key + "' to index");
    if (*path.index >= list.size())
      throw config_error(origin, 0, key_path_text,
                         "index out of range (the list has " + std::to_string(list.size()) + " entries)");
    list[*path.index] = value;
    return;
  }
  if (!path.subkey.empty()) {
    YAML::Node map = section[path.key];
    if (!map.IsDefined() || map.IsNull()) {
      map = YAML::Node(YAML::NodeType::Map);
      section[path.key] = map;
    }
    if (!map.IsMap())
      throw config_error(origin, 0, key_path_text,
                         "'" + path.section + "." + path.key + "' is not a map to set a key in");
    map[path.subkey] = value;
    return;
  }
  section[path.key] = value;
  // Setting one key of an exclusive pair replaces the other ("--set deputy.thrust_accel_mps2=2e-4").
  const std::string full = path.section + "." + path.key;
  for (const auto& [first, second] : exclusive_pairs()) {
    const std::string other = full == first ? second : full == second ? first : std::string();
    if (!other.empty()) section.remove(other.substr(other.find('.') + 1));
  }
}

}  // namespace

void config_document::set(const std::string& key_path_text, const std::string& value_yaml, const std::string& origin) {
  const key_path path = parse_key_path(key_path_text, origin);
  const YAML::Node value = override_value(key_path_text, value_yaml, origin);
  // The document is shared by copies (shared_ptr); an override edits a private copy.
  // Node::operator= would write through to the shared node, so the clone is bound with reset().
  // A tree no other document holds (one an earlier set() cloned: a sweep point's second
  // axis) is already private and is edited in place, saving a clone of the whole tree.
  // Every value is written after the last check that can throw; a throw may leave an
  // undefined entry where a missing key was looked up, and every caller discards a
  // document whose set() threw.
  const bool shared = m_impl.use_count() > 1;
  std::shared_ptr<impl> edited = m_impl;
  if (shared) {
    edited = std::make_shared<impl>();
    edited->source_name = m_impl->source_name;
    edited->overridden = m_impl->overridden;
    edited->root.reset(YAML::Clone(m_impl->root));
  }
  YAML::Node& root = edited->root;
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw config_error(m_impl->source_name, 1, "", "the config must be a map");
  if (path.key.empty()) {  // a top-level scalar such as `model`
    root[path.section] = value;
  } else {
    YAML::Node section = root[path.section];
    if (!section.IsDefined() || section.IsNull()) {
      section = YAML::Node(YAML::NodeType::Map);
      root[path.section] = section;
    }
    if (!section.IsMap())
      throw config_error(m_impl->source_name, line_of(section), path.section, "must be a map of keys");
    set_in_section(section, path, key_path_text, value, origin);
  }
  edited->overridden[path.text()] = origin;
  m_impl = edited;
}

void config_document::apply_override(const std::string& assignment, const std::string& origin) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) throw config_error(origin, 0, assignment, "expected key.path=value");
  std::string key = assignment.substr(0, equals);
  key.erase(key.find_last_not_of(" \t") + 1);
  key.erase(0, key.find_first_not_of(" \t"));
  set(key, assignment.substr(equals + 1), origin);
}

}  // namespace roeopt
