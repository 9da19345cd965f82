#pragma once
// Internal to src/solve: the option checks shared by the minimizers' validate().
#include <sstream>
#include <string>

#include "ets/error.h"

namespace ets::detail {

/// `value` as an ostream writes it by default (used in option errors and summary messages).
template <class T>
std::string str(T value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

/// Throws the InputError of key "solver.<method>.<name>" = `value` unless `ok`; `valid` says
/// what the key must be.
inline void require_option(bool ok, const char* method, const char* name, double value,
                           const std::string& valid) {
  if (!ok)
    throw InputError("solver", std::string("solver.") + method + "." + name, str(value), valid);
}

}  // namespace ets::detail
