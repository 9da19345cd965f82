#pragma once
// Reads and validates a TOML case file. The only file that sees toml++ is src/io/case_file.cpp.
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/io/case_spec.h"

namespace ets {

/// Reads `path`, applies `overrides` ("section.key=value", value parsed as TOML), and validates
/// every key. Throws InputError naming the file, key, value and valid range on a missing key,
/// a wrong type, an out-of-range value or an unknown key.
CaseSpec read_case(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from text (`path` is used for messages and to resolve particles.file).
CaseSpec parse_case(const std::string& text, const std::string& path,
                    const std::vector<std::string>& overrides = {});

/// The effective case of `spec` (every key written out) with [container] replaced by the final
/// geometry and [particles] by `file = particles_file` alone: parse_case of the result, with a
/// path in the folder against which `particles_file` is relative, rebuilds the final state
/// (final.toml, read by `ets verify`). The cylinder's lower punch must be at z = 0 and the box
/// must be lo = (−Lx/2, −Ly/2, 0), as the case format describes them.
std::string final_case_text(const CaseSpec& spec, const Container& final_container,
                            const std::string& particles_file);

}  // namespace ets
