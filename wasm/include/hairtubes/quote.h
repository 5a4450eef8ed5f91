// Input bytes inside an error message: always valid UTF-8, so every status JSON can be written (docs: issue 12).
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace hairtubes {

// `bytes` as printable, valid UTF-8: well-formed UTF-8 is kept, every other byte (invalid or truncated
// sequences, control characters) becomes \xNN and a backslash becomes "\\". At most `maxBytes` input bytes are
// quoted, cut at a character boundary, with "…" appended when the input was longer.
std::string quoteInput(std::string_view bytes, size_t maxBytes = 32);

// The length of the well-formed UTF-8 sequence at the start of `s` (1–4), or 0 if it is not one (overlong forms,
// surrogates and code points above U+10FFFF are not well-formed).
size_t utf8SequenceLength(std::string_view s);

}  // namespace hairtubes
