// Text that quotes a file's raw bytes, made safe to print or to store as JSON.
#pragma once

#include <string>
#include <string_view>

namespace durer {

// `text` with every byte that is not part of a valid UTF-8 sequence written as the four
// characters \xNN (hex); valid text comes back unchanged.
std::string escape_invalid_utf8(std::string_view text);

// The same, and control characters (bytes below 0x20, and 0x7f) escaped too: the text then
// prints as one line and cannot drive a terminal.
std::string escape_unprintable(std::string_view text);

}  // namespace durer
