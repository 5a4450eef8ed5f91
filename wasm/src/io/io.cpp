// Reader entry points (docs/method.md §1): format dispatch, meshes handed over as index buffers (glTF via three.js),
// and the one decimal parser both readers share.
#include <cerrno>
#include <cstdint>
#include <charconv>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>

#include "hairtubes/io.h"
#include "hairtubes/quote.h"

namespace hairtubes {

namespace {

bool equalsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return true;
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::optional<double> parseDecimal(std::string_view token) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  size_t i = 0;
  bool negative = false;
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) negative = token[i++] == '-';
  const std::string_view body = token.substr(i);
  const double sign = negative ? -1.0 : 1.0;
  // Special values are handled here so both builds agree on every spelling (MSVC writes "-nan(ind)").
  if (equalsNoCase(body, "inf") || equalsNoCase(body, "infinity")) return sign * kInf;
  if (equalsNoCase(body.substr(0, 3), "nan") &&
      (body.size() == 3 || (body[3] == '(' && body.back() == ')')))
    return std::numeric_limits<double>::quiet_NaN();

  // Strict syntax: digits [. digits] [e [sign] digits], at least one mantissa digit. No hex, no spaces, so
  // from_chars and strtod see exactly the inputs on which both are correctly rounded.
  size_t p = 0, mantissaDigits = 0;
  long decimalExponent = 0;   // of the leading significant digit, to classify range errors
  bool seenSignificant = false;
  long integerDigits = 0;
  while (p < body.size() && isDigit(body[p])) {
    if (body[p] != '0' || seenSignificant) { seenSignificant = true; ++integerDigits; }
    ++p, ++mantissaDigits;
  }
  long leadingFractionZeros = 0;
  if (p < body.size() && body[p] == '.') {
    ++p;
    while (p < body.size() && isDigit(body[p])) {
      if (!seenSignificant) {
        if (body[p] == '0') ++leadingFractionZeros; else seenSignificant = true;
      }
      ++p, ++mantissaDigits;
    }
  }
  if (mantissaDigits == 0) return std::nullopt;
  long exponent = 0;
  if (p < body.size() && (body[p] == 'e' || body[p] == 'E')) {
    ++p;
    bool expNegative = false;
    if (p < body.size() && (body[p] == '+' || body[p] == '-')) expNegative = body[p++] == '-';
    if (p == body.size() || !isDigit(body[p])) return std::nullopt;
    while (p < body.size() && isDigit(body[p])) {
      if (exponent < 100000) exponent = exponent * 10 + (body[p] - '0');
      ++p;
    }
    if (expNegative) exponent = -exponent;
  }
  if (p != body.size()) return std::nullopt;
  if (!seenSignificant) return sign * 0.0;
  decimalExponent = exponent + (integerDigits > 0 ? integerDigits : -leadingFractionZeros);
  const double outOfRange = decimalExponent > 0 ? sign * kInf : sign * 0.0;

  // Clinger's fast path: a mantissa of at most 15 digits and |exponent| ≤ 22 are both exact doubles, so one
  // IEEE multiply or divide is the correctly rounded result — identical in both builds and ~10× cheaper than
  // musl's strtod, which made wasm parsing 4× slower than native. Everything else takes the general path.
  {
    uint64_t digits = 0;
    int count = 0;
    long fraction = 0;
    bool inFraction = false, fits = true;
    for (char c : body) {
      if (c == '.') { inFraction = true; continue; }
      if (!isDigit(c)) break;
      if (digits == 0 && c == '0') { fraction += inFraction; continue; }  // leading zeros carry no digits
      if (++count > 15) { fits = false; break; }
      digits = digits * 10 + uint64_t(c - '0');
      fraction += inFraction;
    }
    const long e = exponent - fraction;
    if (fits && e >= -22 && e <= 22) {
      static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                          1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
      const double m = double(digits);
      return sign * (e >= 0 ? m * kPow10[e] : m / kPow10[-e]);
    }
  }

  double magnitude = 0;
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  // libstdc++: locale-free and correctly rounded.
  const auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), magnitude);
  if (ec == std::errc::result_out_of_range) return outOfRange;
  if (ec != std::errc() || ptr != body.data() + body.size()) return std::nullopt;
#else
  // libc++ (Emscripten) has no floating from_chars; musl's strtod is correctly rounded and its locale is "C".
  char small[128];
  std::string large;
  const char* text = small;
  if (body.size() < sizeof small) {
    body.copy(small, body.size());
    small[body.size()] = '\0';
  } else {
    large.assign(body);
    text = large.c_str();
  }
  char* endPtr = nullptr;
  errno = 0;
  magnitude = std::strtod(text, &endPtr);
  if (endPtr != text + body.size()) return std::nullopt;
  if (errno == ERANGE && (magnitude == 0 || magnitude == kInf)) return outOfRange;
#endif
  return sign * magnitude;
}

Result<PolyMesh> readMesh(std::string_view bytes, std::string_view format) {
  const std::string_view body = bytes.substr(0, 3) == "\xEF\xBB\xBF" ? bytes.substr(3) : bytes;  // a BOM
  const bool plyMagic = body.substr(0, 4) == "ply\n" || body.substr(0, 5) == "ply\r\n";
  if (format == "obj") {
    // Read as OBJ, a PLY fails on its first binary or `element` line, and the message would never say PLY.
    if (plyMagic)
      return Result<PolyMesh>::failure(Status::error(
          StatusCode::ParseError, "line 1: this is a PLY file (it starts with 'ply'), not an OBJ: open it as .ply"));
    return readObj(bytes);
  }
  if (format == "ply") return readPly(bytes);
  if (format == "auto") return plyMagic ? readPly(bytes) : readObj(bytes);
  return Result<PolyMesh>::failure(Status::error(
      StatusCode::InvalidArgument, "unknown mesh format '" + quoteInput(format) + "' (obj, ply or auto)"));
}

Result<PolyMesh> meshFromIndexed(const float* positions, size_t nverts, const uint32_t* indices, size_t nidx,
                                 const uint32_t* faceSizes, size_t nfaces, const float* uvs,
                                 const float* colors) {
  using R = Result<PolyMesh>;
  auto invalid = [](std::string msg) { return R::failure(Status::error(StatusCode::InvalidArgument, msg)); };
  if (nverts > 0 && positions == nullptr) return invalid("positions missing for " + std::to_string(nverts) + " vertices");
  if (nidx > 0 && indices == nullptr) return invalid("indices missing");
  if (nverts > std::numeric_limits<uint32_t>::max() || nidx > std::numeric_limits<uint32_t>::max())
    return invalid("mesh too large (more than 2^32 vertices or indices)");
  if (faceSizes == nullptr) {
    if (nidx % 3 != 0) return invalid("triangle index count " + std::to_string(nidx) + " is not a multiple of 3");
    nfaces = nidx / 3;
  } else {
    size_t total = 0;
    for (size_t f = 0; f < nfaces; ++f) {
      if (faceSizes[f] < 3)
        return invalid("face " + std::to_string(f) + " has " + std::to_string(faceSizes[f]) + " corners (needs at least 3)");
      total += faceSizes[f];
      if (total > nidx) break;
    }
    if (total != nidx) return invalid("face sizes do not sum to the index count " + std::to_string(nidx));
  }
  for (size_t i = 0; i < nidx; ++i) {
    if (indices[i] >= nverts)
      return invalid("index " + std::to_string(i) + ": vertex " + std::to_string(indices[i]) + " out of range (" +
                     std::to_string(nverts) + " vertices)");
  }
  try {
    PolyMesh mesh;
    mesh.positions.resize(nverts);
    for (size_t v = 0; v < nverts; ++v)
      mesh.positions[v] = Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    if (colors != nullptr) {
      mesh.vertexColor.resize(nverts);
      for (size_t v = 0; v < nverts; ++v)
        mesh.vertexColor[v] = Vec3(colors[3 * v], colors[3 * v + 1], colors[3 * v + 2]);
    }
    mesh.faceVerts.assign(indices, indices + nidx);
    mesh.faceStart.resize(nfaces + 1);
    mesh.faceStart[0] = 0;
    for (size_t f = 0; f < nfaces; ++f)
      mesh.faceStart[f + 1] = mesh.faceStart[f] + (faceSizes ? faceSizes[f] : 3u);
    if (uvs != nullptr) {  // per-vertex UVs become per-corner (§1)
      mesh.cornerUV.resize(nidx);
      for (size_t i = 0; i < nidx; ++i) mesh.cornerUV[i] = Vec2(uvs[2 * indices[i]], uvs[2 * indices[i] + 1]);
    }
    return R::success(std::move(mesh));
  } catch (const std::bad_alloc&) {
    return R::failure(Status::error(StatusCode::Internal, "out of memory reading indexed mesh"));
  }
}

}  // namespace hairtubes
