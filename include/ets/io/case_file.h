#pragma once
// Reads and validates a TOML case file. The only file that sees toml++ is src/io/case_file.cpp.
#include <string>
#include <vector>

#include "ets/io/case_spec.h"

namespace ets {

/// Reads `path`, applies `overrides` ("section.key=value", value parsed as TOML), and validates
/// every key. Throws InputError naming the file, key, value and valid range on a missing key,
/// a wrong type, an out-of-range value or an unknown key.
CaseSpec read_case(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from text (`path` is used for messages and to resolve particles.file).
CaseSpec parse_case(const std::string& text, const std::string& path,
                    const std::vector<std::string>& overrides = {});

}  // namespace ets
