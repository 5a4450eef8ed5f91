// Wavefront OBJ reader (docs/method.md §1): polygons kept as polygons, UVs per corner, all-or-nothing attributes.
// Works on the bytes in place: tokens are string_views, numbers parsed without per-token allocation.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "hairtubes/io.h"
#include "hairtubes/quote.h"

namespace hairtubes {

namespace {

using R = Result<PolyMesh>;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Whitespace-separated tokens of one logical line.
struct Tokens {
  std::string_view rest;
  std::string_view next() {
    size_t i = 0;
    while (i < rest.size() && isSpace(rest[i])) ++i;
    size_t j = i;
    while (j < rest.size() && !isSpace(rest[j])) ++j;
    std::string_view t = rest.substr(i, j - i);
    rest = rest.substr(j);
    return t;
  }
};

// The eight bytes at p as a word, the first byte lowest.
uint64_t load8(const char* p) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
#else
  uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = w << 8 | uint8_t(p[i]);
  return w;
#endif
}

bool parseInt(std::string_view s, int64_t& out) {
  // Common case by hand, [-] and at most 18 digits (no overflow); the rest as from_chars reads it.
  const size_t sign = !s.empty() && s[0] == '-' ? 1 : 0;
  if (s.size() > sign && s.size() - sign <= 18) {
    int64_t v = 0;
    size_t i = sign;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) v = v * 10 + (s[i] - '0');
    if (i == s.size()) {
      out = sign ? -v : v;
      return true;
    }
  }
  if (s.empty()) return false;
  const char* b = s.data();
  if (*b == '+') ++b;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(b, s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// parseDecimal's result for the common plain decimal, in one pass: [sign] digits [. digits], at most 15
// significant digits and 22 fraction digits (Clinger's exact case, as in parseDecimal). Anything else (an
// exponent, inf/nan, more digits, a bad character) goes to parseDecimal itself, so every result is its result.
double plainValue(bool negative, uint64_t digits, int fraction) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const double sign = negative ? -1.0 : 1.0;
  if (digits == 0) return sign * 0.0;
  return sign * (fraction > 0 ? double(digits) / kPow10[fraction] : double(digits) * kPow10[0]);
}

std::optional<double> parseNumber(std::string_view t) {
  size_t i = 0;
  const bool negative = !t.empty() && t[0] == '-';
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) ++i;
  uint64_t digits = 0;
  int count = 0, fraction = 0, mantissaDigits = 0;
  bool inFraction = false;
  for (; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '.' && !inFraction) {
      inFraction = true;
      continue;
    }
    if (c < '0' || c > '9') return parseDecimal(t);
    ++mantissaDigits;
    if (digits == 0 && c == '0') {  // leading zeros carry no digits
      fraction += inFraction;
      continue;
    }
    if (++count > 15) return parseDecimal(t);
    digits = digits * 10 + uint64_t(c - '0');
    fraction += inFraction;
  }
  if (mantissaDigits == 0 || fraction > 22) return parseDecimal(t);
  return plainValue(negative, digits, fraction);
}

bool isIdentifier(std::string_view s) {
  if (s.empty()) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    if (!alpha && !(i > 0 && c >= '0' && c <= '9')) return false;
  }
  return true;
}

// Statements we know and do not need (grouping, materials, smoothing, lines, points, free-form geometry).
bool isIgnoredKeyword(std::string_view k) {
  static constexpr std::string_view kIgnored[] = {
      "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p", "mg", "lod", "maplib", "usemap", "cstype",
      "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con",
      "c_interp", "d_interp", "bevel", "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh", "res"};
  for (std::string_view i : kIgnored)
    if (k == i) return true;
  return false;
}

std::string lineError(size_t line, const std::string& what) { return "line " + std::to_string(line) + ": " + what; }

class ObjReader {
 public:
  explicit ObjReader(std::string_view bytes) : bytes_(bytes) {}

  R run() {
    size_t pos = 0, physicalLine = 0;
    if (bytes_.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // a UTF-8 byte-order mark (Windows tools write one)
    while (pos < bytes_.size())
      if (!lines(pos, physicalLine, 4096)) return R::failure(failure_);
    return finish();
  }

 private:
  // Up to `count` logical lines from pos; false (failure_ set) on an error. One call per few thousand lines, so
  // wasm runs the loop in optimized code (chunked.h). No destructible local lives across the loop: in wasm (JS
  // exceptions) every call that may throw while one does goes through an invoke_* trampoline in JS, which was a
  // third of the parse.
  [[gnu::noinline]] bool lines(size_t& pos, size_t& physicalLine, size_t count) {
    std::string& joined = joined_;  // only used for `\` continuations
    for (size_t k = 0; k < count && pos < bytes_.size(); ++k) {
      if (plainLine(pos, physicalLine)) continue;
      const size_t startLine = physicalLine + 1;
      std::string_view line = nextPhysical(pos, physicalLine);
      if (endsWithBackslash(line)) {  // rare: join the continued lines into one buffer
        joined.clear();
        while (endsWithBackslash(line)) {
          joined.append(trimRight(line).substr(0, trimRight(line).size() - 1)).push_back(' ');
          if (pos >= bytes_.size()) { line = {}; break; }
          line = nextPhysical(pos, physicalLine);
        }
        joined.append(line);
        line = joined;
      }
      if (Status s = statement(line, startLine); !s.ok()) {
        failure_ = s;
        return false;
      }
    }
    return true;
  }

  // The common lines in one pass over their bytes: `v` with 3 to 7 numbers, `f` with 3 or more corners of plain
  // indices (v, v/vt, v//vn, v/vt/vn), each token ended by whitespace, the line by '\n' or the input's end. Anything
  // else (a comment, a continuation, an error) returns false having changed nothing, and the line is read by
  // statement(): the same values either way, as the numbers go through parseNumber's own rule.
  static bool isSeparator(char c) { return isSpace(c) || c == '\n'; }

  // The run of decimal digits at q, appended to `value` (value·10^k + the k digits; wraps past 19 digits, which
  // callers reject by the count); q moves past it. Eight bytes at a time while eight remain (a digit's value per
  // byte, combined by three multiplies), so a number costs a few operations, not a multiply-add chain per digit.
  static void digitRun(const char*& q, const char* end, uint64_t& value) {
    static constexpr uint64_t kPow10[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};
    while (end - q >= 8) {
      const uint64_t w = load8(q);
      // Per byte b (no borrow or carry reaches a byte below the first non-digit): x = b − '0' is a digit's value
      // iff x < 10, i.e. neither x nor x + 0x76 has its top bit set.
      const uint64_t x = w - 0x3030303030303030ull;
      const uint64_t nonDigit = (x | (x + 0x7676767676767676ull)) & 0x8080808080808080ull;
      const int k = nonDigit ? __builtin_ctzll(nonDigit) / 8 : 8;
      if (k == 0) return;
      uint64_t v = x << (64 - 8 * k);  // the k digits in the top bytes, zeros (leading zeros) below
      v = ((v & 0x0F0F0F0F0F0F0F0Full) * 2561) >> 8;
      v = ((v & 0x00FF00FF00FF00FFull) * 6553601) >> 16;
      v = ((v & 0x0000FFFF0000FFFFull) * 42949672960001ull) >> 32;
      value = value * kPow10[k] + v;
      q += k;
      if (k < 8) return;
    }
    for (; q < end && unsigned(*q - '0') < 10; ++q) value = value * 10 + uint64_t(*q - '0');
  }

  bool plainLine(size_t& pos, size_t& physicalLine) {
    const char* q = bytes_.data() + pos;
    const char* end = bytes_.data() + bytes_.size();
    if (end - q < 2 || q[1] != ' ' || (q[0] != 'v' && q[0] != 'f')) return false;
    q += 2;
    const bool ok = q[-2] == 'v' ? plainVertex(q, end, physicalLine + 1) : plainFace(q, end, physicalLine + 1);
    if (!ok) return false;
    pos = size_t(q - bytes_.data()) + 1;  // q is at the '\n' or the end
    ++physicalLine;
    return true;
  }

  // One number token at q (not a separator); q moves to its end.
  static bool plainNumber(const char*& q, const char* end, double& out) {
    const char* start = q;
    const bool negative = *q == '-';
    if (*q == '-' || *q == '+') ++q;
    // parseNumber's fast case, fused with finding the token's end: [sign] digits [. digits], then a separator.
    // Up to 19 digits cannot overflow, and leading zeros add nothing to `digits`, so
    // `digits` < 10^15 is parseNumber's "at most 15 significant digits". Anything else goes to parseNumber.
    uint64_t digits = 0;
    const char* intStart = q;
    digitRun(q, end, digits);
    size_t mantissaDigits = size_t(q - intStart), fraction = 0;
    if (q < end && *q == '.') {
      const char* fractionStart = ++q;
      digitRun(q, end, digits);
      fraction = size_t(q - fractionStart);
      mantissaDigits += fraction;
    }
    if ((q == end || isSeparator(*q)) && mantissaDigits > 0 && mantissaDigits <= 19 && digits < 1000000000000000ull &&
        fraction <= 22) {
      out = plainValue(negative, digits, int(fraction));
      return true;
    }
    for (; q < end && !isSeparator(*q); ++q)
      if (*q == '#' || *q == '\\') return false;  // a comment or a continuation: statement() cuts the line there
    const std::optional<double> x = parseNumber(std::string_view(start, size_t(q - start)));
    if (!x) return false;
    out = *x;
    return true;
  }

  bool plainVertex(const char*& q, const char* end, size_t lineNo) {
    double x[7];
    int n = 0;
    while (true) {
      while (q < end && isSpace(*q)) ++q;
      if (q == end || *q == '\n') break;
      if (n == 7 || !plainNumber(q, end, x[n])) return false;
      ++n;
    }
    if (n < 3) return false;
    addVertex(x, n, lineNo);
    return true;
  }

  // A [-]index of at most 9 digits at q, resolved as resolve() does; false for anything else.
  static bool plainIndex(const char*& q, const char* end, size_t count, uint32_t& out) {
    const bool negative = q < end && *q == '-';
    if (negative) ++q;
    const char* digitsStart = q;
    uint64_t i = 0;
    digitRun(q, end, i);
    // None, 0, or a tenth digit (resolve() reads it; i is exact up to 19)
    if (q == digitsStart || q - digitsStart > 9 || i == 0) return false;
    const int64_t zeroBased = negative ? int64_t(count) - int64_t(i) : int64_t(i) - 1;
    if (zeroBased < 0) return false;
    out = uint32_t(zeroBased);
    return true;
  }

  bool plainFace(const char*& q, const char* end, size_t lineNo) {
    const size_t first = mesh_.faceVerts.size();
    bool allUV = true, ok = true;
    while (ok) {
      while (q < end && isSpace(*q)) ++q;
      if (q == end || *q == '\n') break;
      uint32_t v = 0, vt = 0;
      bool hasVT = false;
      ok = plainIndex(q, end, mesh_.positions.size(), v);
      if (ok && q < end && *q == '/') {
        ++q;
        if (q < end && *q != '/' && !isSeparator(*q)) {
          ok = plainIndex(q, end, texcoords_.size(), vt);
          hasVT = true;
        }
        if (ok && q < end && *q == '/')  // the normal's index: read by no one, but no third '/'
          for (++q; q < end && !isSeparator(*q); ++q)
            if (*q == '/' || *q == '#' || *q == '\\') ok = false;
      }
      ok = ok && (q == end || isSeparator(*q));
      allUV = allUV && hasVT;
      mesh_.faceVerts.push_back(v);
      uvIndex_.push_back(vt);
    }
    if (!ok || mesh_.faceVerts.size() - first < 3) {
      mesh_.faceVerts.resize(first);
      uvIndex_.resize(first);
      return false;
    }
    endFace(allUV, lineNo);
    return true;
  }

  static std::string_view trimRight(std::string_view s) {
    while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
    return s;
  }
  static bool endsWithBackslash(std::string_view s) {
    s = trimRight(s);
    return !s.empty() && s.back() == '\\';
  }
  std::string_view nextPhysical(size_t& pos, size_t& lineNo) const {
    // A plain loop: lines are short, and wasm's memchr (find) cost more than the scan.
    size_t nl = pos;
    while (nl < bytes_.size() && bytes_[nl] != '\n') ++nl;
    std::string_view line = bytes_.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineNo;
    return line;
  }

  Status error(size_t line, const std::string& what) const {
    return Status::error(StatusCode::ParseError, lineError(line, what));
  }

  Status statement(std::string_view line, size_t lineNo) {
    for (size_t i = 0; i < line.size(); ++i)
      if (line[i] == '#') {
        line = line.substr(0, i);
        break;
      }
    Tokens tokens{line};
    const std::string_view keyword = tokens.next();
    if (keyword.empty()) return Status::success();
    if (keyword == "v") return vertex(tokens, lineNo);
    if (keyword == "vt") return texcoord(tokens, lineNo);
    if (keyword == "f" || keyword == "fo") return face(tokens, lineNo);
    if (isIgnoredKeyword(keyword)) return Status::success();
    if (!isIdentifier(keyword)) return error(lineNo, "not an OBJ statement");
    if (unknownLines_++ == 0) {
      firstUnknownLine_ = lineNo;
      firstUnknown_ = quoteInput(keyword);  // an identifier: ASCII, only cut
    }
    return Status::success();
  }

  Status numbers(Tokens& tokens, size_t lineNo, double* out, int maxCount, int& count) {
    count = 0;
    for (std::string_view t = tokens.next(); !t.empty(); t = tokens.next()) {
      const std::optional<double> x = parseNumber(t);
      if (!x) return error(lineNo, "bad number '" + quoteInput(t) + "'");
      if (count < maxCount) out[count] = *x;
      ++count;
    }
    return Status::success();
  }

  Status vertex(Tokens& tokens, size_t lineNo) {
    double x[7];
    int n = 0;
    if (Status s = numbers(tokens, lineNo, x, 7, n); !s.ok()) return s;
    if (n < 3) return error(lineNo, "vertex with " + std::to_string(n) + " coordinates (needs 3)");
    if (n > 7) return error(lineNo, "vertex with " + std::to_string(n) + " values (at most x y z w r g b)");
    addVertex(x, n, lineNo);
    return Status::success();
  }

  void addVertex(const double* x, int n, size_t lineNo) {
    mesh_.positions.emplace_back(x[0], x[1], x[2]);
    // `v x y z r g b` (and `v x y z w r g b`): the trailing three are a colour. Kept only while every vertex has
    // one (all or nothing, finish()).
    if (n >= 6) {
      if (verticesWithoutColor_ == 0) colors_.emplace_back(x[n - 3], x[n - 2], x[n - 1]);
    } else {
      if (verticesWithoutColor_++ == 0) firstVertexWithoutColorLine_ = lineNo;
    }
  }

  Status texcoord(Tokens& tokens, size_t lineNo) {
    double x[3] = {0, 0, 0};
    int n = 0;
    if (Status s = numbers(tokens, lineNo, x, 3, n); !s.ok()) return s;
    if (n < 1 || n > 3) return error(lineNo, "texture coordinate with " + std::to_string(n) + " values");
    texcoords_.emplace_back(x[0], x[1]);
    return Status::success();
  }

  // A 1-based or negative (relative) index into a list of `count` items, as 0-based; positive indices are
  // range-checked at the end (files may reference vertices defined later).
  Status resolve(std::string_view text, size_t count, const char* what, size_t lineNo, uint32_t& out) {
    int64_t i = 0;
    if (!parseInt(text, i)) return error(lineNo, std::string("bad ") + what + " index '" + quoteInput(text) + "'");
    if (i == 0) return error(lineNo, std::string(what) + " index 0 (OBJ indices start at 1)");
    int64_t zeroBased = i > 0 ? i - 1 : int64_t(count) + i;
    if (zeroBased < 0 || zeroBased > int64_t(std::numeric_limits<uint32_t>::max()) - 1)
      return error(lineNo, std::string(what) + " index " + std::to_string(i) + " out of range (" +
                               std::to_string(count) + (what[0] == 'f' ? " vertices)" : " texture coordinates)"));
    out = uint32_t(zeroBased);
    return Status::success();
  }

  Status face(Tokens& tokens, size_t lineNo) {
    const size_t first = mesh_.faceVerts.size();
    bool allUV = true;
    for (std::string_view t = tokens.next(); !t.empty(); t = tokens.next()) {
      // v, v/vt, v//vn, v/vt/vn
      const size_t s1 = t.find('/');
      const std::string_view vPart = t.substr(0, s1);
      std::string_view vtPart;
      if (s1 != std::string_view::npos) {
        const size_t s2 = t.find('/', s1 + 1);
        vtPart = t.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
        if (s2 != std::string_view::npos && t.find('/', s2 + 1) != std::string_view::npos)
          return error(lineNo, "bad face corner '" + quoteInput(t) + "'");
      }
      uint32_t v = 0, vt = 0;
      if (Status s = resolve(vPart, mesh_.positions.size(), "face", lineNo, v); !s.ok()) return s;
      if (!vtPart.empty()) {
        if (Status s = resolve(vtPart, texcoords_.size(), "texture", lineNo, vt); !s.ok()) return s;
      } else {
        allUV = false;
      }
      mesh_.faceVerts.push_back(v);
      uvIndex_.push_back(vt);
    }
    const size_t corners = mesh_.faceVerts.size() - first;
    if (corners < 3) return error(lineNo, "face with " + std::to_string(corners) + " corners (needs at least 3)");
    endFace(allUV, lineNo);
    return Status::success();
  }

  void endFace(bool allUV, size_t lineNo) {
    mesh_.faceStart.push_back(uint32_t(mesh_.faceVerts.size()));
    faceLine_.push_back(uint32_t(lineNo));
    faceHasUV_.push_back(allUV);
    if (!allUV && facesWithoutUV_++ == 0) firstFaceWithoutUVLine_ = lineNo;
  }

  R finish() {
    const size_t nf = mesh_.faceCount(), nv = mesh_.positions.size(), nt = texcoords_.size();
    if (nf == 0) {
      if (unknownLines_ > 0)
        return R::failure(error(firstUnknownLine_, "unknown statement '" + firstUnknown_ + "'"));
      return R::failure(Status::error(StatusCode::EmptyMesh,
                                      "OBJ has no faces (" + std::to_string(nv) + " vertices)"));
    }
    // Per face only when some index may be out of range (the largest ones say).
    const bool mayFail = *std::max_element(mesh_.faceVerts.begin(), mesh_.faceVerts.end()) >= nv ||
                         (facesWithoutUV_ < nf && *std::max_element(uvIndex_.begin(), uvIndex_.end()) >= nt);
    for (size_t f = 0; f < nf && mayFail; ++f) {
      for (uint32_t c = mesh_.faceStart[f]; c < mesh_.faceStart[f + 1]; ++c) {
        if (mesh_.faceVerts[c] >= nv)
          return R::failure(error(faceLine_[f], "face index " + std::to_string(uint64_t(mesh_.faceVerts[c]) + 1) +
                                                    " out of range (" + std::to_string(nv) + " vertices)"));
        if (faceHasUV_[f] && uvIndex_[c] >= nt)
          return R::failure(error(faceLine_[f], "texture index " + std::to_string(uint64_t(uvIndex_[c]) + 1) +
                                                    " out of range (" + std::to_string(nt) + " texture coordinates)"));
      }
    }
    // Attributes are all or nothing (§1): a partial set would leave some strands without a value.
    if (facesWithoutUV_ == 0) {
      mesh_.cornerUV.resize(mesh_.faceVerts.size());
      for (size_t c = 0; c < uvIndex_.size(); ++c) mesh_.cornerUV[c] = texcoords_[uvIndex_[c]];
    } else if (facesWithoutUV_ < nf) {
      mesh_.warnings.push_back("UVs dropped: " + std::to_string(facesWithoutUV_) + " of " + std::to_string(nf) +
                               " faces have no vt indices (first: line " + std::to_string(firstFaceWithoutUVLine_) + ")");
    }
    if (verticesWithoutColor_ == 0 && nv > 0) {
      mesh_.vertexColor = std::move(colors_);
    } else if (verticesWithoutColor_ < nv) {
      mesh_.warnings.push_back("vertex colours dropped: " + std::to_string(verticesWithoutColor_) + " of " +
                               std::to_string(nv) + " vertices have none (first: line " +
                               std::to_string(firstVertexWithoutColorLine_) + ")");
    }
    if (unknownLines_ > 0)
      mesh_.warnings.push_back("ignored " + std::to_string(unknownLines_) +
                               (unknownLines_ == 1 ? " line" : " lines") + " with unknown statements (first: line " +
                               std::to_string(firstUnknownLine_) + " '" + firstUnknown_ + "')");
    return R::success(std::move(mesh_));
  }

  std::string_view bytes_;
  std::string joined_;
  Status failure_;
  PolyMesh mesh_;
  std::vector<Vec2> texcoords_;
  std::vector<Vec3> colors_;
  std::vector<uint32_t> uvIndex_;   // per corner (valid where the face has UVs)
  std::vector<uint32_t> faceLine_;  // per face, for deferred range errors
  std::vector<bool> faceHasUV_;
  size_t facesWithoutUV_ = 0, verticesWithoutColor_ = 0;
  size_t firstFaceWithoutUVLine_ = 0, firstVertexWithoutColorLine_ = 0;  // named in the warnings
  size_t unknownLines_ = 0, firstUnknownLine_ = 0;
  std::string firstUnknown_;
};

}  // namespace

Result<PolyMesh> readObj(std::string_view bytes) {
  try {
    return ObjReader(bytes).run();
  } catch (const std::bad_alloc&) {
    return R::failure(Status::error(StatusCode::Internal, "out of memory reading OBJ"));
  } catch (...) {
    return R::failure(Status::error(StatusCode::Internal, "unexpected exception reading OBJ"));
  }
}

}  // namespace hairtubes
