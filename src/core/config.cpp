#include "tograsp/core/config.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::core {

struct Config::State {
  std::filesystem::path file;
  nlohmann::json used = nlohmann::json::object();
};

struct Config::Node {
  YAML::Node yaml;
};

namespace {

template <class T>
const char* type_name();
template <>
const char* type_name<bool>() {
  return "a boolean";
}
template <>
const char* type_name<int>() {
  return "an integer";
}
template <>
const char* type_name<double>() {
  return "a number";
}
template <>
const char* type_name<std::string>() {
  return "a string";
}
template <>
const char* type_name<std::vector<double>>() {
  return "a list of numbers";
}
template <>
const char* type_name<std::vector<int>>() {
  return "a list of integers";
}
template <>
const char* type_name<std::vector<std::string>>() {
  return "a list of strings";
}

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

std::string join_key(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

nlohmann::json::json_pointer pointer_for(const std::string& dotted) {
  std::string ptr;
  std::size_t start = 0;
  while (start <= dotted.size() && !dotted.empty()) {
    const std::size_t dot = dotted.find('.', start);
    // RFC 6901 escapes: a key may hold '~' or '/' (found by fuzz/).
    std::string part = dotted.substr(start, dot - start);
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (part[i] == '~')
        part.replace(i, 1, "~0"), ++i;
      else if (part[i] == '/')
        part.replace(i, 1, "~1"), ++i;
    }
    ptr += "/" + part;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return nlohmann::json::json_pointer(ptr);
}

}  // namespace

Config::Config(std::shared_ptr<State> state, std::unique_ptr<Node> node, std::string key_path)
    : state_(std::move(state)), node_(std::move(node)), key_path_(std::move(key_path)) {}

Config::~Config() = default;
Config::Config(const Config& other)
    : state_(other.state_),
      node_(std::make_unique<Node>(*other.node_)),
      key_path_(other.key_path_) {}
Config& Config::operator=(const Config& other) {
  if (this != &other) {
    state_ = other.state_;
    node_ = std::make_unique<Node>(*other.node_);
    key_path_ = other.key_path_;
  }
  return *this;
}

Config Config::parse(std::string_view text, const std::filesystem::path& origin) {
  auto state = std::make_shared<State>();
  state->file = origin;
  auto node = std::make_unique<Node>();
  try {
    node->yaml = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw InputError(origin.string(), "line " + std::to_string(e.mark.line + 1),
                     "valid YAML (" + e.msg + ")");
  }
  if (!node->yaml.IsMap()) throw InputError(origin.string(), "top level", "a YAML mapping");
  return Config(state, std::move(node), "");
}

Config Config::load(const std::filesystem::path& file) {
  return parse(read_file(file, kMaxConfigBytes), file);
}

std::string Config::where(const std::string& key) const {
  const std::string k = join_key(key_path_, key);
  return k.empty() ? state_->file.string() : state_->file.string() + ": " + k;
}

const std::filesystem::path& Config::file() const {
  return state_->file;
}

bool Config::has(const std::string& key) const {
  return bool(node_->yaml[key]);
}

template <class T>
T Config::get(const std::string& key) const {
  const YAML::Node value = node_->yaml[key];
  if (!value) throw InputError(where(key), "", std::string(type_name<T>()) + " (missing)");
  const bool shape_ok = IsVector<T>::value ? value.IsSequence() : value.IsScalar();
  T result{};
  try {
    if (!shape_ok) throw YAML::Exception(YAML::Mark(), "shape");
    result = value.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(where(key), "", type_name<T>());
  }
  state_->used[pointer_for(join_key(key_path_, key))] = result;
  return result;
}

template <class T>
T Config::get_or(const std::string& key, const T& fallback) const {
  if (has(key)) return get<T>(key);
  state_->used[pointer_for(join_key(key_path_, key))] = fallback;
  return fallback;
}

#define TOGRASP_CONFIG_TYPE(T)                         \
  template T Config::get<T>(const std::string&) const; \
  template T Config::get_or<T>(const std::string&, const T&) const;
TOGRASP_CONFIG_TYPE(bool)
TOGRASP_CONFIG_TYPE(int)
TOGRASP_CONFIG_TYPE(double)
TOGRASP_CONFIG_TYPE(std::string)
TOGRASP_CONFIG_TYPE(std::vector<double>)
TOGRASP_CONFIG_TYPE(std::vector<int>)
TOGRASP_CONFIG_TYPE(std::vector<std::string>)
#undef TOGRASP_CONFIG_TYPE

std::filesystem::path Config::path(const std::string& key) const {
  std::filesystem::path p = get<std::string>(key);
  if (p.empty()) throw InputError(where(key), "", "a non-empty path");
  if (p.is_relative()) p = state_->file.parent_path() / p;
  return p.lexically_normal();
}

Config Config::section(const std::string& key) const {
  const YAML::Node value = node_->yaml[key];
  if (!value || !value.IsMap()) throw InputError(where(key), "", "a mapping");
  auto node = std::make_unique<Node>();
  node->yaml = value;
  return Config(state_, std::move(node), join_key(key_path_, key));
}

std::vector<std::string> Config::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_->yaml) {
    // YAML allows a mapping or a list as a key ("? a: b"); a config never has one.
    if (!kv.first.IsScalar())
      throw InputError(where(), "a key", "plain text, not a mapping or list");
    // A dot separates the levels of a key path (objects.count), so it cannot be inside a key.
    const std::string& key = kv.first.Scalar();
    if (key.empty() || key.find('.') != std::string::npos)
      throw InputError(where(), "key '" + key.substr(0, 40) + "'", "a non-empty key without '.'");
    out.push_back(key);
  }
  return out;
}

void Config::check_keys(std::initializer_list<std::string_view> allowed) const {
  check_keys(std::vector<std::string_view>(allowed));
}

void Config::check_keys(const std::vector<std::string_view>& allowed) const {
  for (const std::string& key : keys()) {
    bool ok = false;
    for (std::string_view a : allowed) ok = ok || key == a;
    if (ok) continue;
    std::string list;
    for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    throw InputError(where(key), "unknown key", "one of: " + list);
  }
}

nlohmann::json Config::used() const {
  return state_->used;
}

}  // namespace tograsp::core
