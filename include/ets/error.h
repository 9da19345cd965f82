#pragma once
// The input-error channel. Bad input throws InputError at the boundary (case reader, CLI, bed
// file); non-convergence is a status in a Summary; a broken invariant is an assert.
#include <stdexcept>
#include <string>

namespace ets {

/// Bad input: names where it came from (file), what (key), the offending value and what is valid.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& value,
             const std::string& valid)
      : std::runtime_error(file + ": " + key + " = " + value + ": " + valid),
        file_(file), key_(key), value_(value), valid_(valid) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& valid() const { return valid_; }

 private:
  std::string file_, key_, value_, valid_;
};

}  // namespace ets
