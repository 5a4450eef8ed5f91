// PLY reader (docs/method.md §1): ascii and binary (both endians), faces of any size, every scalar type and its old
// name. Counts in the header are checked against the bytes present before anything is allocated.
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "hairtubes/io.h"
#include "hairtubes/quote.h"

namespace hairtubes {

namespace {

using R = Result<PolyMesh>;

enum class Scalar { I8, U8, I16, U16, I32, U32, F32, F64 };

bool scalarFromName(std::string_view n, Scalar& out) {
  struct Entry { std::string_view a, b; Scalar s; };
  static constexpr Entry kTypes[] = {
      {"int8", "char", Scalar::I8},     {"uint8", "uchar", Scalar::U8},   {"int16", "short", Scalar::I16},
      {"uint16", "ushort", Scalar::U16}, {"int32", "int", Scalar::I32},    {"uint32", "uint", Scalar::U32},
      {"float32", "float", Scalar::F32}, {"float64", "double", Scalar::F64}};
  for (const Entry& e : kTypes) {
    if (n == e.a || n == e.b) { out = e.s; return true; }
  }
  return false;
}

size_t scalarSize(Scalar s) {
  switch (s) {
    case Scalar::I8: case Scalar::U8: return 1;
    case Scalar::I16: case Scalar::U16: return 2;
    case Scalar::I32: case Scalar::U32: case Scalar::F32: return 4;
    case Scalar::F64: return 8;
  }
  return 1;
}

bool isFloat(Scalar s) { return s == Scalar::F32 || s == Scalar::F64; }

struct Property {
  std::string name;
  bool list = false;
  Scalar countType = Scalar::U8;
  Scalar type = Scalar::F32;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  size_t headerLine = 0;
  std::vector<Property> props;
  int find(std::string_view n) const {
    for (size_t i = 0; i < props.size(); ++i)
      if (props[i].name == n) return int(i);
    return -1;
  }
};

enum class Format { Ascii, LittleEndian, BigEndian };

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string_view nextWord(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && isSpace(s[i])) ++i;
  size_t j = i;
  while (j < s.size() && !isSpace(s[j])) ++j;
  std::string_view w = s.substr(i, j - i);
  s = s.substr(j);
  return w;
}

bool littleEndianHost() {
  const uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// The body as a stream of values: binary (either endian) or ascii tokens.
class ValueStream {
 public:
  ValueStream(std::string_view body, Format format) : body_(body), format_(format) {}

  size_t remaining() const { return body_.size() - pos_; }
  size_t position() const { return pos_; }

  // Reads one value of type t as a double (integers are exact in a double up to 2^53; ours are ≤ 32 bits).
  bool read(Scalar t, double& out) {
    if (format_ == Format::Ascii) {
      std::string_view rest = body_.substr(pos_);
      const size_t before = rest.size();
      std::string_view w = nextWord(rest);
      pos_ += before - rest.size();
      if (w.empty()) return false;
      if (isFloat(t)) {
        const std::optional<double> x = parseDecimal(w);
        if (!x) return false;
        out = *x;
        return true;
      }
      int64_t i = 0;
      const char* b = w.data() + (w[0] == '+' ? 1 : 0);
      const auto [ptr, ec] = std::from_chars(b, w.data() + w.size(), i);
      if (ec != std::errc() || ptr != w.data() + w.size()) return false;
      out = double(i);
      return true;
    }
    const size_t n = scalarSize(t);
    if (remaining() < n) return false;
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + pos_, n);
    pos_ += n;
    if ((format_ == Format::LittleEndian) != littleEndianHost())
      for (size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    switch (t) {
      case Scalar::I8: { int8_t v; std::memcpy(&v, raw, 1); out = v; break; }
      case Scalar::U8: { uint8_t v; std::memcpy(&v, raw, 1); out = v; break; }
      case Scalar::I16: { int16_t v; std::memcpy(&v, raw, 2); out = v; break; }
      case Scalar::U16: { uint16_t v; std::memcpy(&v, raw, 2); out = v; break; }
      case Scalar::I32: { int32_t v; std::memcpy(&v, raw, 4); out = v; break; }
      case Scalar::U32: { uint32_t v; std::memcpy(&v, raw, 4); out = v; break; }
      case Scalar::F32: { float v; std::memcpy(&v, raw, 4); out = v; break; }
      case Scalar::F64: { double v; std::memcpy(&v, raw, 8); out = v; break; }
    }
    return true;
  }

 private:
  std::string_view body_;
  Format format_;
  size_t pos_ = 0;
};

Status headerError(size_t line, const std::string& what) {
  return Status::error(StatusCode::ParseError, "PLY header line " + std::to_string(line) + ": " + what);
}
Status elementError(const std::string& element, uint64_t index, const std::string& what) {
  return Status::error(StatusCode::ParseError, "PLY " + quoteInput(element, 64) + " " + std::to_string(index) + ": " + what);
}

double colorScale(Scalar t) {
  if (isFloat(t)) return 1.0;
  if (t == Scalar::U16) return 1.0 / 65535.0;
  return 1.0 / 255.0;
}

class PlyReader {
 public:
  explicit PlyReader(std::string_view bytes) : bytes_(bytes) {}

  R run() {
    if (Status s = header(); !s.ok()) return R::failure(s);
    if (Status s = checkSizes(); !s.ok()) return R::failure(s);
    ValueStream in(bytes_.substr(bodyStart_), format_);
    for (const Element& e : elements_) {
      Status s = e.name == "vertex" ? vertices(e, in) : e.name == "face" ? faces(e, in) : skip(e, in);
      if (!s.ok()) return R::failure(s);
    }
    trailingData(in);
    return finish();
  }

 private:
  Status header() {
    size_t pos = bytes_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0, line = 0;  // a UTF-8 byte-order mark
    bool sawFormat = false;
    while (true) {
      if (pos >= bytes_.size()) return headerError(line, "no end_header");
      size_t nl = bytes_.find('\n', pos);
      if (nl == std::string_view::npos) return headerError(line + 1, "no end_header");
      std::string_view text = bytes_.substr(pos, nl - pos);
      pos = nl + 1;
      ++line;
      if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
      std::string_view rest = text;
      const std::string_view word = nextWord(rest);
      if (line == 1) {
        if (word != "ply" || !nextWord(rest).empty()) return headerError(1, "not a PLY file (no 'ply' magic)");
        continue;
      }
      if (word == "end_header") break;
      if (word.empty() || word == "comment" || word == "obj_info") continue;
      if (word == "format") {
        const std::string_view f = nextWord(rest);
        if (f == "ascii") format_ = Format::Ascii;
        else if (f == "binary_little_endian") format_ = Format::LittleEndian;
        else if (f == "binary_big_endian") format_ = Format::BigEndian;
        else return headerError(line, "unknown format '" + quoteInput(f) + "'");
        sawFormat = true;
      } else if (word == "element") {
        Element e;
        e.name = std::string(nextWord(rest));  // kept whole; messages quote it (escaped, cut)
        const std::string_view c = nextWord(rest);
        const auto [ptr, ec] = std::from_chars(c.data(), c.data() + c.size(), e.count);
        if (e.name.empty() || c.empty() || ec != std::errc() || ptr != c.data() + c.size())
          return headerError(line, "bad element declaration");
        e.headerLine = line;
        elements_.push_back(std::move(e));
      } else if (word == "property") {
        if (elements_.empty()) return headerError(line, "property before any element");
        Property p;
        std::string_view t = nextWord(rest);
        if (t == "list") {
          p.list = true;
          const std::string_view ct = nextWord(rest);
          if (!scalarFromName(ct, p.countType) || isFloat(p.countType))
            return headerError(line, "bad list count type '" + quoteInput(ct) + "'");
          t = nextWord(rest);
        }
        if (!scalarFromName(t, p.type)) return headerError(line, "unknown property type '" + quoteInput(t) + "'");
        p.name = std::string(nextWord(rest));
        if (p.name.empty()) return headerError(line, "property without a name");
        // Which of the two would we read? Only in the elements we read: a skipped one's names matter to nobody.
        const Element& e = elements_.back();
        if ((e.name == "vertex" || e.name == "face") && e.find(p.name) >= 0)
          return headerError(line, "element " + quoteInput(e.name, 64) + " declares property \"" +
                                       quoteInput(p.name, 64) + "\" twice");
        elements_.back().props.push_back(std::move(p));
      } else {
        return headerError(line, "unknown keyword '" + quoteInput(word) + "'");
      }
    }
    if (!sawFormat) return headerError(line, "no format line");
    bodyStart_ = pos;
    return Status::success();
  }

  // Every element needs a minimum number of bytes; refuse counts the file cannot hold before allocating.
  Status checkSizes() const {
    // ascii: the last value of the file may lack its separator
    const uint64_t limit = uint64_t(bytes_.size() - bodyStart_) + (format_ == Format::Ascii ? 1 : 0);
    uint64_t needed = 0;
    for (const Element& e : elements_) {
      uint64_t perElement = 0;
      for (const Property& p : e.props)
        perElement += format_ == Format::Ascii ? 2 : scalarSize(p.list ? p.countType : p.type);
      if (perElement == 0) continue;
      if (e.count > (limit - needed) / perElement)
        return headerError(e.headerLine, "element '" + quoteInput(e.name, 64) + "' count " + std::to_string(e.count) +
                                             " does not fit in the " + std::to_string(bytes_.size() - bodyStart_) +
                                             " bytes of data");
      needed += e.count * perElement;
    }
    return Status::success();
  }

  // Data past what the header states is not read: a header that undercounts would lose faces without a word.
  void trailingData(const ValueStream& in) {
    if (elements_.empty()) return;
    const Element& last = elements_.back();
    const std::string stated = "element " + quoteInput(last.name, 64) + " " + std::to_string(last.count) +
                               ", header line " + std::to_string(last.headerLine);
    const size_t at = bodyStart_ + in.position();
    if (format_ != Format::Ascii) {
      if (at < bytes_.size())
        mesh_.warnings.push_back("ignored " + std::to_string(bytes_.size() - at) +
                                 " bytes of data past the header's counts (" + stated + ")");
      return;
    }
    size_t lines = 0, firstLine = 0;
    bool content = false;  // the current line has a token
    for (size_t i = at; i <= bytes_.size(); ++i) {
      if (i == bytes_.size() || bytes_[i] == '\n') {
        if (content && lines++ == 0) firstLine = lineAt(i);
        content = false;
      } else if (!isSpace(bytes_[i])) {
        content = true;
      }
    }
    if (lines > 0)
      mesh_.warnings.push_back("ignored " + std::to_string(lines) + (lines == 1 ? " line" : " lines") +
                               " of data past the header's counts (" + stated + "; first: line " +
                               std::to_string(firstLine) + ")");
  }

  // The 1-based line of byte `at` (a line's newline belongs to it).
  size_t lineAt(size_t at) const {
    size_t line = 1;
    for (size_t i = 0; i < at && i < bytes_.size(); ++i) line += bytes_[i] == '\n';
    return line;
  }

  Status skip(const Element& e, ValueStream& in) {
    // No properties: nothing to read, however large the count (checkSizes cannot bound it; found by fuzz_ply as
    // a 5e16-iteration loop).
    if (e.props.empty()) return Status::success();
    double x = 0;
    for (uint64_t i = 0; i < e.count; ++i) {
      for (const Property& p : e.props) {
        if (!in.read(p.list ? p.countType : p.type, x)) return elementError(e.name, i, "unexpected end of data");
        if (!p.list) continue;
        if (x < 0) return elementError(e.name, i, "negative list size");
        const uint64_t n = uint64_t(x);
        if (format_ != Format::Ascii && n * scalarSize(p.type) > in.remaining())
          return elementError(e.name, i, "unexpected end of data");
        for (uint64_t k = 0; k < n; ++k)
          if (!in.read(p.type, x)) return elementError(e.name, i, "unexpected end of data");
      }
    }
    return Status::success();
  }

  Status vertices(const Element& e, ValueStream& in) {
    if (sawVertices_) return headerError(e.headerLine, "second vertex element");
    sawVertices_ = true;
    const int ix = e.find("x"), iy = e.find("y"), iz = e.find("z");
    if (ix < 0 || iy < 0 || iz < 0) return headerError(e.headerLine, "vertex element without x, y, z");
    int iu = -1, iv = -1;
    static constexpr std::string_view kUV[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (const auto& names : kUV) {
      if (iu < 0 && e.find(names[0]) >= 0 && e.find(names[1]) >= 0) { iu = e.find(names[0]); iv = e.find(names[1]); }
    }
    const int ir = e.find("red"), ig = e.find("green"), ib = e.find("blue");
    const bool hasColor = ir >= 0 && ig >= 0 && ib >= 0;
    for (int i : {ix, iy, iz, iu, iv, ir, ig, ib})
      if (i >= 0 && e.props[size_t(i)].list) return headerError(e.headerLine, "vertex coordinate declared as a list");
    mesh_.positions.reserve(e.count);  // bounded by checkSizes()
    if (iu >= 0) vertexUV_.reserve(e.count);
    if (hasColor) mesh_.vertexColor.reserve(e.count);
    std::vector<double> value(e.props.size(), 0.0);
    for (uint64_t i = 0; i < e.count; ++i) {
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.list) {
          if (!in.read(p.type, value[k])) return elementError("vertex", i, "unexpected end of data or bad number");
          continue;
        }
        double n = 0, x = 0;
        if (!in.read(p.countType, n) || n < 0) return elementError("vertex", i, "bad list size");
        for (uint64_t j = 0; j < uint64_t(n); ++j)
          if (!in.read(p.type, x)) return elementError("vertex", i, "unexpected end of data");
      }
      mesh_.positions.emplace_back(value[size_t(ix)], value[size_t(iy)], value[size_t(iz)]);
      if (iu >= 0) vertexUV_.emplace_back(value[size_t(iu)], value[size_t(iv)]);
      if (hasColor)
        mesh_.vertexColor.emplace_back(value[size_t(ir)] * colorScale(e.props[size_t(ir)].type),
                                       value[size_t(ig)] * colorScale(e.props[size_t(ig)].type),
                                       value[size_t(ib)] * colorScale(e.props[size_t(ib)].type));
    }
    return Status::success();
  }

  Status faces(const Element& e, ValueStream& in) {
    if (sawFaces_) return headerError(e.headerLine, "second face element");
    sawFaces_ = true;
    int iv = e.find("vertex_indices");
    if (iv < 0) iv = e.find("vertex_index");
    if (iv < 0 || !e.props[size_t(iv)].list) return headerError(e.headerLine, "face element without a vertex_indices list");
    const int itc = e.find("texcoord");  // per-corner UVs as 2n floats (MeshLab)
    bool allTexcoords = itc >= 0 && e.props[size_t(itc)].list;
    uint64_t badTexcoords = 0, firstBadTexcoords = 0;  // for the warning
    mesh_.faceStart.reserve(e.count + 1);
    std::vector<double> tc;
    for (uint64_t i = 0; i < e.count; ++i) {
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        double x = 0;
        if (!in.read(p.list ? p.countType : p.type, x)) return elementError("face", i, "unexpected end of data");
        if (!p.list) continue;
        if (x < 0) return elementError("face", i, "negative list size");
        const uint64_t n = uint64_t(x);
        if (format_ != Format::Ascii && n * scalarSize(p.type) > in.remaining())
          return elementError("face", i, "unexpected end of data");
        if (int(k) == iv && n < 3)
          return elementError("face", i, std::to_string(n) + " corners (needs at least 3)");
        if (int(k) == itc) tc.clear();
        for (uint64_t j = 0; j < n; ++j) {
          if (!in.read(p.type, x)) return elementError("face", i, "unexpected end of data or bad number");
          if (int(k) == iv) {
            if (!(x >= 0) || x != std::floor(x) || x >= double(std::numeric_limits<uint32_t>::max()))
              return elementError("face", i, "bad vertex index " + std::to_string(x));
            mesh_.faceVerts.push_back(uint32_t(x));
          } else if (int(k) == itc) {
            tc.push_back(x);
          }
        }
        if (int(k) == iv) mesh_.faceStart.push_back(uint32_t(mesh_.faceVerts.size()));
      }
      if (itc >= 0 && e.props[size_t(itc)].list) {
        const size_t corners = mesh_.faceStart.back() - mesh_.faceStart[mesh_.faceStart.size() - 2];
        if (tc.size() != 2 * corners) {
          if (badTexcoords++ == 0) firstBadTexcoords = i;
          allTexcoords = false;
        } else if (allTexcoords) {
          for (size_t c = 0; c < corners; ++c) faceUV_.emplace_back(tc[2 * c], tc[2 * c + 1]);
        }
      }
    }
    if (itc >= 0 && !allTexcoords) {
      faceUV_.clear();
      mesh_.warnings.push_back(
          badTexcoords > 0
              ? "UVs dropped: " + std::to_string(badTexcoords) + " of " + std::to_string(e.count) +
                    " face texcoord lists do not hold 2 values per corner (first: face " +
                    std::to_string(firstBadTexcoords) + ")"
              : std::string("UVs dropped: the face texcoord property is not a list"));
    }
    return Status::success();
  }

  R finish() {
    const size_t nv = mesh_.positions.size();
    for (size_t f = 0; f < mesh_.faceCount(); ++f) {
      for (uint32_t c = mesh_.faceStart[f]; c < mesh_.faceStart[f + 1]; ++c)
        if (mesh_.faceVerts[c] >= nv)
          return R::failure(elementError("face", f, "vertex index " + std::to_string(mesh_.faceVerts[c]) +
                                                        " out of range (" + std::to_string(nv) + " vertices)"));
    }
    if (mesh_.faceCount() == 0)
      return R::failure(Status::error(StatusCode::EmptyMesh, "PLY has no faces (" + std::to_string(nv) + " vertices)"));
    if (!vertexUV_.empty()) {  // per-vertex UVs become per-corner; they win over face texcoords
      mesh_.cornerUV.resize(mesh_.faceVerts.size());
      for (size_t c = 0; c < mesh_.faceVerts.size(); ++c) mesh_.cornerUV[c] = vertexUV_[mesh_.faceVerts[c]];
    } else if (faceUV_.size() == mesh_.faceVerts.size()) {
      mesh_.cornerUV = std::move(faceUV_);
    }
    return R::success(std::move(mesh_));
  }

  std::string_view bytes_;
  Format format_ = Format::Ascii;
  size_t bodyStart_ = 0;
  std::vector<Element> elements_;
  PolyMesh mesh_;
  std::vector<Vec2> vertexUV_, faceUV_;
  bool sawVertices_ = false, sawFaces_ = false;
};

}  // namespace

Result<PolyMesh> readPly(std::string_view bytes) {
  try {
    return PlyReader(bytes).run();
  } catch (const std::bad_alloc&) {
    return R::failure(Status::error(StatusCode::Internal, "out of memory reading PLY"));
  } catch (...) {
    return R::failure(Status::error(StatusCode::Internal, "unexpected exception reading PLY"));
  }
}

}  // namespace hairtubes
