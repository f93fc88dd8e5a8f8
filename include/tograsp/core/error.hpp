#pragma once
// Error policy: invalid input throws InputError naming where (file), what (field) and the
// expectation; failures of the environment (disk, permissions) throw IoError. The CLI turns
// both into one line on stderr and a non-zero exit.
#include <stdexcept>
#include <string>

namespace tograsp::core {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad user input. what() reads "<where>: <field>: expected <expectation>" (parts left empty
// are omitted), e.g. "lib/knife_0003/mesh.ply: vertex 12: expected finite coordinates".
class InputError : public Error {
 public:
  InputError(const std::string& where, const std::string& field, const std::string& expected);
  explicit InputError(const std::string& message) : Error(message) {}
};

// A filesystem or environment failure (cannot create, write or rename a file).
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace tograsp::core
