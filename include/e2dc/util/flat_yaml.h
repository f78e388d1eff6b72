// A reader for the flat `key: value` YAML files in config/ (comments with #, no nesting), so the
// trainer reads the same files the ROS launch files load as parameters without another library.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace e2dc {

struct KeyValue {
  std::string key;
  std::string value;
  int line = 0;
};

// Parses text; on a malformed line returns false with *error naming the line.
bool parseFlatYaml(const std::string& text, std::vector<KeyValue>* out, std::string* error);
bool readFlatYaml(const std::string& path, std::vector<KeyValue>* out, std::string* error);

// Strict conversions: the whole string must be the value. They fill *error naming the key.
bool parseInt(const std::string& key, const std::string& s, long long* out, std::string* error);
bool parseDouble(const std::string& key, const std::string& s, double* out, std::string* error);
bool parseBool(const std::string& key, const std::string& s, bool* out, std::string* error);

}  // namespace e2dc
