#include "tograsp/core/error.hpp"

namespace tograsp::core {
namespace {
std::string compose(const std::string& where, const std::string& field,
                    const std::string& expected) {
  std::string msg = where;
  if (!field.empty()) msg += (msg.empty() ? "" : ": ") + field;
  if (!expected.empty()) msg += (msg.empty() ? "expected " : ": expected ") + expected;
  return msg;
}
}  // namespace

InputError::InputError(const std::string& where, const std::string& field,
                       const std::string& expected)
    : Error(compose(where, field, expected)) {}

}  // namespace tograsp::core
