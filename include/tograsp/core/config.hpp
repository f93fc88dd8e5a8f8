#pragma once
// YAML configuration read into typed structs. A Config is a view of one mapping of a file;
// every read is checked (type, presence, unknown keys) and recorded, so that the settings
// actually used, defaults included, can be logged and saved beside the outputs.
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace tograsp::core {

class Config {
 public:
  // Parses a YAML file whose top level must be a mapping. Throws InputError naming the file
  // (missing, unreadable, bad YAML with its line, not a mapping).
  static Config load(const std::filesystem::path& file);
  // Same for text; `origin` names it in messages and anchors relative paths.
  static Config parse(std::string_view text, const std::filesystem::path& origin);

  ~Config();
  Config(const Config&);
  Config& operator=(const Config&);

  // Supported T: bool, int, double, std::string, std::vector<double|int|std::string>.
  // Throws InputError "<file>: <key path>: expected <type>" when missing or mistyped.
  template <class T>
  T get(const std::string& key) const;
  template <class T>
  T get_or(const std::string& key, const T& fallback) const;
  // A path value; relative paths are taken relative to the config file's directory.
  std::filesystem::path path(const std::string& key) const;

  bool has(const std::string& key) const;
  // The nested mapping under `key`; throws if missing or not a mapping.
  Config section(const std::string& key) const;
  // Keys of this mapping, in file order.
  std::vector<std::string> keys() const;
  // Throws InputError naming the first key not in `allowed` and listing the allowed ones.
  void check_keys(std::initializer_list<std::string_view> allowed) const;
  void check_keys(const std::vector<std::string_view>& allowed) const;

  // "<file>: <key path>" for messages about this mapping or one of its keys.
  std::string where(const std::string& key = "") const;
  const std::filesystem::path& file() const;
  // Everything read so far from the whole file (shared by all sections), defaults included.
  nlohmann::json used() const;

 private:
  struct State;
  struct Node;
  Config(std::shared_ptr<State> state, std::unique_ptr<Node> node, std::string key_path);
  std::shared_ptr<State> state_;
  std::unique_ptr<Node> node_;
  std::string key_path_;
};

}  // namespace tograsp::core
