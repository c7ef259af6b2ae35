// The solve config's public face: config_error, and config_document's parse and resolve.
// The schema is config_schema, the decoder config_decoder, the resolved YAML
// config_writer, `--set` config_set_path, and the YAML text guards yaml_reader.
#include "io/case_config.hpp"
#include "io/config_decoder.hpp"
#include "io/config_writer.hpp"
#include "io/yaml_reader.hpp"

namespace roeopt {

namespace {

std::string format_what(const std::string& file, int line, const std::string& key, const std::string& rule) {
  // Line 0 is no line: a flag ("--truth: key ..."), a whole file ("x.yaml: cannot read
  // the file") or a key the file lacks where another key or a flag needs it ("x.yaml:
  // key 'epoch': --opm needs an epoch"), rather than "x.yaml:0: ...".
  std::string out = line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
  if (!key.empty()) out += "key '" + key + "': ";
  return out + rule;
}

}  // namespace

config_error::config_error(std::string file, int line, std::string key, std::string rule)
    : std::runtime_error(format_what(file, line, key, rule)),
      m_file(std::move(file)),
      m_key(std::move(key)),
      m_rule(std::move(rule)),
      m_line(line) {}

config_document config_document::load_file(const std::string& path) { return parse(read_yaml_file(path), path); }

config_document config_document::parse(const std::string& text, const std::string& source_name) {
  config_document doc;
  doc.m_impl = std::make_shared<impl>();
  doc.m_impl->source_name = source_name;
  doc.m_impl->root = load_yaml(text, source_name);
  return doc;
}

case_config config_document::resolve(config_text text) const {
  decoded_config decoded = decode_config(*m_impl);
  if (text == config_text::written) decoded.config.resolved_yaml = write_resolved_yaml(decoded.config, decoded.written);
  return decoded.config;
}

case_config load_case_config(const std::string& path, const std::vector<std::string>& overrides,
                             const std::vector<flag_assignment>& flags) {
  config_document doc = config_document::load_file(path);
  for (const auto& assignment : overrides) doc.apply_override(assignment);
  for (const auto& [flag, assignment] : flags) doc.apply_override(assignment, flag);
  return doc.resolve();
}

}  // namespace roeopt
