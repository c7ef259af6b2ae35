#pragma once
// The solve config's decoder: the parsed document (config_document's state) to a
// validated case_config, every rejection a config_error naming the file, line, key and
// rule (or "--set" for an overridden key). Internal to src/io.
#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

#include "io/case_config.hpp"
#include "io/config_writer.hpp"

namespace roeopt {

// What config_document holds (its private impl is this, so the decoder can read it).
struct document_state {
  std::string source_name;
  YAML::Node root;
  // Key paths changed by set() and the origin of each ("--set", "--truth", a sweep
  // file): errors about them (or inside them) cite it.
  std::map<std::string, std::string> overridden;
};

struct config_document::impl : document_state {};

struct decoded_config {
  case_config config;  // without resolved_yaml
  config_as_written written;
};

// Decodes and validates; throws config_error.
decoded_config decode_config(const document_state& doc);

}  // namespace roeopt
