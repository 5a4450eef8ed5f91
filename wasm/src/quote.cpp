// quote.h: escaping input bytes for error messages.
#include "hairtubes/quote.h"

#include <algorithm>

namespace hairtubes {

size_t utf8SequenceLength(std::string_view s) {
  if (s.empty()) return 0;
  const auto b = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  // Unicode Table 3-7: the second byte's range depends on the first (no overlongs, surrogates or > U+10FFFF).
  size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if (c == 0xED) n = 3, hi = 0x9F;
  else if (c >= 0xE1 && c <= 0xEF) n = 3;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (s.size() < n || b(1) < lo || b(1) > hi) return 0;
  for (size_t i = 2; i < n; ++i)
    if (b(i) < 0x80 || b(i) > 0xBF) return 0;
  return n;
}

std::string quoteInput(std::string_view bytes, size_t maxBytes) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(std::min(bytes.size(), maxBytes) + 8);
  size_t i = 0;
  while (i < bytes.size()) {
    const size_t n = utf8SequenceLength(bytes.substr(i));
    const size_t take = n == 0 ? 1 : n;
    if (i + take > maxBytes) break;
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (n == 0 || c < 0x20 || c == 0x7F) {  // invalid, or a control character a terminal would act on
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else if (c == '\\') {
      out += "\\\\";
    } else {
      out.append(bytes.data() + i, take);
    }
    i += take;
  }
  if (i < bytes.size()) out += "\xE2\x80\xA6";  // …
  return out;
}

}  // namespace hairtubes
