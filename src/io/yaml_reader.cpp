#include "io/yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "io/text_util.hpp"

namespace roeopt {

// ---------------------------------------------------------------- the text guards

namespace {

std::string too_large_rule(std::uintmax_t bytes) {
  return "the file is " + std::to_string(bytes) + " bytes, over the limit of " + std::to_string(max_yaml_bytes) +
         " bytes (1 MiB) for configs and sweep files";
}

// A scan of the YAML structure, enough to bound its depth from above (to within a level)
// and to find aliases; yaml-cpp does the real parsing afterwards.
class structure_scan {
 public:
  explicit structure_scan(const std::string& source_name) : m_source(source_name) {}

  void line(std::string_view row) {
    ++m_line;
    const std::size_t indent = std::min(row.find_first_not_of(' '), row.size());
    const bool blank = row.find_first_not_of(" \t\r") == std::string_view::npos;
    if (m_in_block_scalar) {
      if (blank || indent > m_block_scalar_indent) return;
      m_in_block_scalar = false;
    }
    std::size_t i = 0;
    if (m_quote == 0 && m_flow == 0) {
      if (blank || row[indent] == '#') return;
      while (!m_block.empty() && m_block.back() > indent) m_block.pop_back();
      if (m_block.empty() || indent > m_block.back()) {
        m_block.push_back(indent);
        deeper();
      }
      i = indent;
    }
    characters(row, i, indent);
  }

 private:
  void deeper() const {
    const auto depth = m_block.size() + static_cast<std::size_t>(m_flow);
    if (depth > static_cast<std::size_t>(max_yaml_depth))
      throw config_error(m_source, m_line, "",
                         "nested deeper than " + std::to_string(max_yaml_depth) + " levels (the limit)");
  }

  // The characters of `row` from `i` on (`indent`: the row's).
  void characters(std::string_view row, std::size_t i, std::size_t indent) {
    bool node_start = m_quote == 0;  // where a node (and so an alias, quote or bracket) may begin
    for (; i < row.size(); ++i) {
      const char c = row[i];
      const char next = i + 1 < row.size() ? row[i + 1] : ' ';
      const bool next_blank = next == ' ' || next == '\t' || next == '\r';
      if (m_quote != 0) {
        if ((m_quote == '"' && c == '\\') || (c == m_quote && m_quote == '\'' && next == '\''))
          ++i;  // skip the escaped character in "..." or the doubled quote in '...'
        else if (c == m_quote)
          m_quote = 0;
        continue;
      }
      if (c == ' ' || c == '\t' || c == '\r') continue;
      if (c == '#' && (i == 0 || row[i - 1] == ' ' || row[i - 1] == '\t')) break;
      if (node_start && (c == '"' || c == '\'')) {
        m_quote = c;
        node_start = false;
      } else if ((c == '[' || c == '{') && (node_start || m_flow > 0)) {
        ++m_flow;
        deeper();
        node_start = true;
      } else if ((c == ']' || c == '}') && m_flow > 0) {
        --m_flow;
        node_start = false;
      } else if ((c == ',' && m_flow > 0) || (c == ':' && next_blank)) {
        node_start = true;  // after a flow separator or a mapping colon
      } else if (c == '*' && node_start) {
        throw config_error(m_source, m_line, "",
                           "YAML aliases (*name) are not allowed: an alias can expand without bound (an alias "
                           "bomb); write the value out");
      } else if ((c == '-' || c == '?') && node_start && m_flow == 0 && next_blank) {
        if (m_block.empty() || i + 2 > m_block.back()) {
          m_block.push_back(i + 2);
          deeper();
        }
      } else if ((c == '|' || c == '>') && node_start && m_flow == 0) {
        m_in_block_scalar = true;
        m_block_scalar_indent = indent;
        break;
      } else if ((c == '&' || c == '!') && node_start) {
        while (i + 1 < row.size() && row[i + 1] != ' ' && row[i + 1] != '\t') ++i;  // anchor or tag
      } else {
        node_start = false;
      }
    }
  }

  const std::string& m_source;
  std::vector<std::size_t> m_block;  // columns of the open block nodes
  int m_flow = 0;                    // open [ and {
  char m_quote = 0;                  // inside a '...' or "..." scalar
  bool m_in_block_scalar = false;    // inside the lines of a | or > scalar
  std::size_t m_block_scalar_indent = 0;
  int m_line = 0;
};

}  // namespace

void check_yaml_text(const std::string& text, const std::string& source_name) {
  if (text.size() > max_yaml_bytes) throw config_error(source_name, 0, "", too_large_rule(text.size()));
  structure_scan scan(source_name);
  for (std::size_t start = 0; start < text.size();) {
    const auto end = std::min(text.find('\n', start), text.size());
    scan.line(std::string_view(text.data() + start, end - start));
    start = end + 1;
  }
}

std::string read_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config_error(path, 0, "", "cannot read the file");
  std::error_code error;
  const auto bytes = std::filesystem::file_size(path, error);
  if (!error && bytes > max_yaml_bytes) throw config_error(path, 0, "", too_large_rule(bytes));
  // At most one byte over the limit, whatever the size claimed (/proc files say 0).
  std::string text(max_yaml_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw config_error(path, 0, "", "cannot read the file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_yaml_bytes)
    throw config_error(path, 0, "",
                       "the file is over the limit of " + std::to_string(max_yaml_bytes) +
                           " bytes (1 MiB) for configs and sweep files");
  return text;
}

// ---------------------------------------------------------------- parsing and decoding

YAML::Node load_yaml(const std::string& text, const std::string& source_name) {
  check_yaml_text(text, source_name);
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw config_error(source_name, error.mark.is_null() ? 0 : error.mark.line + 1, "",
                       "YAML syntax error: " + error.msg);
  } catch (const YAML::Exception& error) {
    throw config_error(source_name, error.mark.is_null() ? 0 : error.mark.line + 1, "",
                       std::string("cannot read YAML: ") + error.what());
  }
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  if (node.Tag() == "!") return "the string \"" + node.Scalar() + "\"";
  return node.Scalar();
}

std::optional<double> scalar_double(const YAML::Node& node) {
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

std::string unknown_key_rule(const std::string& name, const std::vector<std::string>& candidates,
                             const std::string& where, const std::string& elsewhere) {
  const std::string best = closest_name(name, candidates);
  if (!best.empty()) return "unknown key in " + where + "; did you mean '" + best + "'?";
  if (!elsewhere.empty()) return "unknown key in " + where + "; did you mean '" + elsewhere + "'?";
  return "unknown key in " + where + " (valid keys: " + join(candidates) + ")";
}

const std::string* yaml_reader::override_origin(const std::string& key) const {
  if (!m_overridden) return nullptr;
  for (const auto& [path, origin] : *m_overridden) {
    if (key == path) return &origin;
    if (key.size() > path.size() && key.compare(0, path.size(), path) == 0 &&
        (key[path.size()] == '.' || key[path.size()] == '['))
      return &origin;
  }
  return nullptr;
}

void yaml_reader::fail(const std::string& key, const YAML::Node& at, const std::string& rule) const {
  fail_at_line(key, line_of(at), rule);
}

void yaml_reader::fail_at_line(const std::string& key, int line, const std::string& rule) const {
  if (const std::string* origin = override_origin(key)) throw config_error(*origin, 0, key, rule);
  throw config_error(m_source, line, key, rule);
}

std::map<std::string, yaml_entry> yaml_reader::entries(const YAML::Node& map, const std::string& path,
                                                       const std::vector<std::string>& allowed,
                                                       std::string (*elsewhere)(const std::string& name)) const {
  if (!map.IsMap()) fail(path, map, "must be a map of keys (got " + describe(map) + ")");
  std::map<std::string, yaml_entry> out;
  const std::string prefix = path.empty() ? std::string() : path + ".";  // of each key's full path
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) fail(path, key, "keys must be plain names");
    const std::string& name = key.Scalar();
    const std::string full = prefix + name;
    // yaml-cpp 0.7 keeps both entries of a repeated key; operator[] would silently use
    // the first, so repetition is an error here.
    if (auto previous = out.find(name); previous != out.end())
      fail(full, key, "key given twice (first at line " + std::to_string(line_of(previous->second.key)) + ")");
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      fail(full, key,
           unknown_key_rule(name, allowed, path.empty() ? m_document : "'" + path + "'",
                            elsewhere ? elsewhere(name) : ""));
    out.emplace(name, yaml_entry{key, it->second});  // new: a repeated key failed above
  }
  return out;
}

double yaml_reader::number(const YAML::Node& value, const YAML::Node& at, const std::string& key) const {
  if (!value.IsScalar() || value.Tag() == "!") fail(key, at, "must be a number (got " + describe(value) + ")");
  const std::optional<double> parsed = scalar_double(value);
  if (!parsed) fail(key, value, "must be a number (got " + describe(value) + ")");
  if (!std::isfinite(*parsed)) fail(key, value, "must be finite (got " + value.Scalar() + ")");
  return *parsed;
}

long long yaml_reader::integer(const YAML::Node& value, const YAML::Node& at, const std::string& key) const {
  if (!value.IsScalar() || value.Tag() == "!") fail(key, at, "must be an integer (got " + describe(value) + ")");
  const std::string& text = value.Scalar();
  long long parsed = 0;
  const char* first = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
  const auto [end, error] = std::from_chars(first, text.data() + text.size(), parsed);
  if (error != std::errc() || end != text.data() + text.size())
    fail(key, value, "must be an integer (got " + describe(value) + ")");
  return parsed;
}

}  // namespace roeopt
