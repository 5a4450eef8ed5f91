// Readers (docs/method.md §1): OBJ and PLY forms, attributes, errors that name the line or element.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <cstring>
#include <string>

#include "hairtubes/io.h"
#include "hairtubes/rng.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

std::vector<uint32_t> faceOf(const PolyMesh& m, size_t f) { return {m.face(f), m.face(f) + m.faceSize(f)}; }

// Byte writers for hand-made binary PLY bodies.
template <class T>
void put(std::string& out, T value, bool bigEndian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (bigEndian)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// 8 vertices; a triangle, a quad and a hexagon (sizes 3/4/6).
const double kPts[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0.5}, {2, 1, 0.25}};
const std::vector<std::vector<uint32_t>> kFaces = {{0, 1, 2}, {0, 2, 3, 1}, {1, 4, 5, 6, 7, 2}};

void expectThreeFaces(const PolyMesh& m) {
  ASSERT_EQ(m.vertexCount(), 8u);
  ASSERT_EQ(m.faceCount(), 3u);
  for (size_t f = 0; f < 3; ++f) EXPECT_EQ(faceOf(m, f), kFaces[f]);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(m.positions[size_t(v)], Vec3(kPts[v][0], kPts[v][1], kPts[v][2]));
}

}  // namespace

TEST(ParseDecimal, KnownAnswers) {
  EXPECT_EQ(*parseDecimal("0.1"), 0.1);
  EXPECT_EQ(*parseDecimal("-2.5e3"), -2500.0);
  EXPECT_EQ(*parseDecimal("+3"), 3.0);
  EXPECT_EQ(*parseDecimal(".5"), 0.5);
  EXPECT_EQ(*parseDecimal("5."), 5.0);
  EXPECT_EQ(*parseDecimal("1E-2"), 0.01);
  EXPECT_EQ(*parseDecimal("0.30000000000000004"), 0.1 + 0.2);
  EXPECT_EQ(*parseDecimal("1e999"), INFINITY);
  EXPECT_EQ(*parseDecimal("-1e999"), -INFINITY);
  EXPECT_EQ(*parseDecimal("1e-999"), 0.0);
  EXPECT_EQ(*parseDecimal("-0"), 0.0);
  EXPECT_TRUE(std::signbit(*parseDecimal("-0.0")));
  EXPECT_TRUE(std::isnan(*parseDecimal("nan")));
  EXPECT_TRUE(std::isnan(*parseDecimal("-nan(ind)")));
  EXPECT_EQ(*parseDecimal("-Infinity"), -INFINITY);
  for (const char* bad : {"", "abc", "1e", "1.5 ", "0x10", "1,5", ".", "-", "e5", "1e+"})
    EXPECT_FALSE(parseDecimal(bad).has_value()) << bad;
}

TEST(Obj, TrianglesQuadsNgonsKept) {
  std::string obj;
  for (auto& p : kPts) obj += "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  obj += "f 1 2 3\nf 1 3 4 2\nf 2 5 6 7 8 3\n";
  Result<PolyMesh> r = readObj(obj);
  ASSERT_TRUE(r.ok()) << r.status.message;
  expectThreeFaces(r.value);
  EXPECT_TRUE(r.value.cornerUV.empty());
  EXPECT_TRUE(r.value.vertexColor.empty());
  EXPECT_TRUE(r.value.warnings.empty());
}

TEST(Obj, SlashFormsAndUVs) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0.25 0.5\nvt 0.75 0.5\nvt 1 1 0\nvn 0 0 1\n";
  for (const char* f : {"f 1/1 2/2 3/3\n", "f 1/1/1 2/2/1 3/3/1\n"}) {
    Result<PolyMesh> r = readObj(verts + f);
    ASSERT_TRUE(r.ok()) << r.status.message;
    ASSERT_EQ(r.value.cornerUV.size(), 3u) << f;
    EXPECT_EQ(r.value.cornerUV[0], Vec2(0.25, 0.5));
    EXPECT_EQ(r.value.cornerUV[1], Vec2(0.75, 0.5));
    EXPECT_EQ(r.value.cornerUV[2], Vec2(1, 1));
  }
  Result<PolyMesh> r = readObj(verts + "f 1//1 2//1 3//1\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(faceOf(r.value, 0), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_TRUE(r.value.cornerUV.empty());
  EXPECT_TRUE(r.value.warnings.empty());
}

TEST(Obj, NegativeIndicesAreRelative) {
  Result<PolyMesh> r = readObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\nv 5 5 5\nv 6 5 5\nf -6 -1 -2\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(faceOf(r.value, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(faceOf(r.value, 1), (std::vector<uint32_t>{0, 5, 4}));
}

// Found by the fuzzer (tests/fuzz/regressions/obj/obj_face_index_of_many_digits.obj): the one-pass reader summed
// every digit of an index into an int64 before checking its length (signed overflow). A long index is now the
// general reader's, which names it as out of range.
TEST(Obj, FaceIndicesOfManyDigitsAreOutOfRange) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (const std::string index : {"1234567890", "63333333333333333333", "-20555555555555555555"}) {
    Result<PolyMesh> r = readObj(verts + "f 1 2 " + index + "\n");
    ASSERT_FALSE(r.ok()) << index;
    EXPECT_NE(r.status.message.find("line 4"), std::string::npos) << r.status.message;
  }
  ASSERT_TRUE(readObj(verts + "f 1 2 000000003\n").ok());  // nine digits: the fast path
}

TEST(Obj, GroupsCommentsCrlfContinuations) {
  const std::string obj =
      "# exported\r\nmtllib hair.mtl\r\no Lock_1\r\ng hair\r\nusemtl mat\r\ns 1\r\n"
      "v 0 0 0 # inline comment\r\nv 1 0 0\r\n\r\n   \r\nv 1 1 0\r\nv 0 1 0\r\n"
      "f 1 2 \\\r\n 3 4\r\nl 1 2\r\np 1\r\nvp 0.5\r\nf 1 3 4";  // no final newline
  Result<PolyMesh> r = readObj(obj);
  ASSERT_TRUE(r.ok()) << r.status.message;
  ASSERT_EQ(r.value.faceCount(), 2u);
  EXPECT_EQ(faceOf(r.value, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(faceOf(r.value, 1), (std::vector<uint32_t>{0, 2, 3}));
  EXPECT_EQ(r.value.positions[2], Vec3(1, 1, 0));
  EXPECT_TRUE(r.value.warnings.empty());
}

TEST(Obj, UVsAreAllOrNothing) {
  Result<PolyMesh> r = readObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1 3 4\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.cornerUV.empty());
  ASSERT_EQ(r.value.warnings.size(), 1u);
  EXPECT_NE(r.value.warnings[0].find("UVs dropped: 1 of 2 faces"), std::string::npos) << r.value.warnings[0];
}

TEST(Obj, VertexColours) {
  Result<PolyMesh> r = readObj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 0.5\nf 1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  ASSERT_EQ(r.value.vertexColor.size(), 3u);
  EXPECT_EQ(r.value.vertexColor[2], Vec3(0, 0, 0.5));
  EXPECT_EQ(r.value.positions[2], Vec3(1, 1, 0));
  Result<PolyMesh> partial = readObj("v 0 0 0 1 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  ASSERT_TRUE(partial.ok());
  EXPECT_TRUE(partial.value.vertexColor.empty());
  EXPECT_EQ(partial.value.warnings.size(), 1u);
}

TEST(Obj, NanCoordinatesAreRead) {
  Result<PolyMesh> r = readObj("v 0 0 0\nv nan 0 0\nv 1 1 0\nf 1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(std::isnan(r.value.positions[1].x()));
}

TEST(Obj, ErrorsNameTheLine) {
  struct Case { std::string text, expected; };
  const std::vector<Case> cases = {
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 9\n", "line 5: face index 9 out of range (4 vertices)"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\n\nf 1 0 2\n", "line 5: face index 0"},
      {"v 0 0 0\nv 1 0 0\nf -3 1 2\n", "line 3: face index -3 out of range (2 vertices)"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\n# c\nf 1 2\n", "line 5: face with 2 corners"},
      {"v 0 0 0\nv 1 x 0\n", "line 2: bad number 'x'"},
      {"v 0 0\n", "line 1: vertex with 2 coordinates"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1/a 2 3\n", "line 4: bad texture index 'a'"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", "line 5: texture index 2 out of range (1 texture coordinates)"},
      {"v 0 0 0\n\x01\x02\x03\n", "line 2: not an OBJ statement"},
      {"hello world\n", "line 1: unknown statement 'hello'"},
      {tubegen::badGarbage(), "line 1: not an OBJ statement"},
  };
  for (const Case& c : cases) {
    Result<PolyMesh> r = readObj(c.text);
    EXPECT_EQ(r.status.code, StatusCode::ParseError) << c.text;
    EXPECT_NE(r.status.message.find(c.expected), std::string::npos) << r.status.message << " | wanted " << c.expected;
  }
  EXPECT_EQ(readObj(tubegen::badEmpty()).status.code, StatusCode::EmptyMesh);
  Result<PolyMesh> outOfRange = readObj(tubegen::badOutOfRangeObj());
  EXPECT_EQ(outOfRange.status.code, StatusCode::ParseError);
  EXPECT_NE(outOfRange.status.message.find("out of range"), std::string::npos) << outOfRange.status.message;
  EXPECT_EQ(readObj("# only a comment\nv 0 0 0\n").status.code, StatusCode::EmptyMesh);
}

TEST(Obj, UnknownStatementsWarnWhenThereAreFaces) {
  Result<PolyMesh> r = readObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nfoo bar\nf 1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  ASSERT_EQ(r.value.warnings.size(), 1u);
  EXPECT_NE(r.value.warnings[0].find("line 4 'foo'"), std::string::npos);
}

TEST(Ply, Ascii) {
  std::string ply =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nproperty float s\nproperty float t\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 8; ++v)
    ply += std::to_string(kPts[v][0]) + " " + std::to_string(kPts[v][1]) + " " + std::to_string(kPts[v][2]) + " " +
           std::to_string(v) + " 0.5 255 0 51\n";
  ply += "3 0 1 2\n4 0 2 3 1\n6 1 4 5 6 7 2\n";
  Result<PolyMesh> r = readPly(ply);
  ASSERT_TRUE(r.ok()) << r.status.message;
  expectThreeFaces(r.value);
  ASSERT_EQ(r.value.cornerUV.size(), 13u);
  EXPECT_EQ(r.value.cornerUV[3 + 3], Vec2(1, 0.5));  // face 1, corner 3 is vertex 1
  ASSERT_EQ(r.value.vertexColor.size(), 8u);
  EXPECT_EQ(r.value.vertexColor[4], Vec3(1, 0, 51.0 / 255.0));
}

// The same mesh in binary: float32 (little endian) or float64 (big endian) coordinates, with an extra
// vertex property, a per-face flag and an extra element that must all be skipped.
std::string binaryPly(bool bigEndian) {
  std::string ply = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 8\n" +
                    (bigEndian ? "property double x\nproperty double y\nproperty double z\n"
                               : "property float32 x\nproperty float32 y\nproperty float32 z\n") +
                    "property int16 confidence\nelement face 3\nproperty uint8 flags\n" +
                    (bigEndian ? "property list uchar ushort vertex_index\n" : "property list uint8 uint32 vertex_indices\n") +
                    "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (auto& p : kPts) {
    for (double x : p) {
      if (bigEndian) put<double>(ply, x, true);
      else put<float>(ply, float(x), false);
    }
    put<int16_t>(ply, -7, bigEndian);
  }
  for (const auto& f : kFaces) {
    put<uint8_t>(ply, 9, bigEndian);
    put<uint8_t>(ply, uint8_t(f.size()), bigEndian);
    for (uint32_t v : f) {
      if (bigEndian) put<uint16_t>(ply, uint16_t(v), true);
      else put<uint32_t>(ply, v, false);
    }
  }
  put<int32_t>(ply, 0, bigEndian);
  put<int32_t>(ply, 1, bigEndian);
  return ply;
}

TEST(Ply, BinaryLittleAndBigEndian) {
  for (bool big : {false, true}) {
    Result<PolyMesh> r = readPly(binaryPly(big));
    ASSERT_TRUE(r.ok()) << r.status.message;
    expectThreeFaces(r.value);
    EXPECT_TRUE(r.value.cornerUV.empty());
  }
}

TEST(Ply, TruncatedAndHugeCountsFail) {
  const std::string full = binaryPly(false);
  // Cut inside the faces: the hexagon (face 2) loses its last index.
  const std::string cut = full.substr(0, full.size() - 8 - 2);
  Result<PolyMesh> r = readPly(cut);
  EXPECT_EQ(r.status.code, StatusCode::ParseError);
  EXPECT_NE(r.status.message.find("face 2"), std::string::npos) << r.status.message;

  // A count the file cannot hold is refused before anything is allocated.
  r = readPly("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty double x\nproperty double y\n"
              "property double z\nelement face 4000000000\nproperty list uchar int vertex_indices\nend_header\n0123");
  EXPECT_EQ(r.status.code, StatusCode::ParseError);
  EXPECT_NE(r.status.message.find("does not fit"), std::string::npos) << r.status.message;
  r = readPly("ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0 0 0\n");
  EXPECT_EQ(r.status.code, StatusCode::ParseError);
}

TEST(Ply, ErrorsNameTheElement) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n";
  struct Case { std::string text, expected; };
  const std::vector<Case> cases = {
      {head + "3 0 1 2\n3 0 1 3\n", "face 1: vertex index 3 out of range (3 vertices)"},
      {head + "3 0 1 2\n2 0 1\n", "face 1: 2 corners"},
      {head + "3 0 1 2\n3 0 -1 2\n", "face 1: bad vertex index"},
      {head + "3 0 1 2\n3 0 1\n", "face 1: unexpected end"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 zz 0\n",
       "vertex 0"},
      {"plyx\nformat ascii 1.0\nend_header\n", "no 'ply' magic"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "header line 4: unknown property type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {"ply\nformat binary_middle_endian 1.0\nend_header\n", "header line 2: unknown format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "without x, y, z"},
  };
  for (const Case& c : cases) {
    Result<PolyMesh> r = readPly(c.text);
    EXPECT_EQ(r.status.code, StatusCode::ParseError) << c.text;
    EXPECT_NE(r.status.message.find(c.expected), std::string::npos) << r.status.message << " | wanted " << c.expected;
  }
}

// Which x would a reader use? Refused by name in the elements read; a skipped element's names matter to nobody.
TEST(Ply, APropertyDeclaredTwiceIsRefusedByName) {
  const std::string head = "ply\nformat ascii 1.0\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\n";
  Result<PolyMesh> r = readPly(head + "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "property float x\n" + faces + "end_header\n0 0 0 5\n1 0 0 5\n0 1 0 5\n3 0 1 2\n");
  EXPECT_EQ(r.status.code, StatusCode::ParseError);
  EXPECT_EQ(r.status.message, "PLY header line 7: element vertex declares property \"x\" twice");
  const std::string xyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  r = readPly(head + xyz + "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 3 0 1 2\n");
  EXPECT_EQ(r.status.message, "PLY header line 9: element face declares property \"vertex_indices\" twice");
  r = readPly(head + xyz + faces + "element edge 1\nproperty int a\nproperty int a\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
              "3 0 1 2\n0 1\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.warnings.empty());
}

// The counts in the header say what is read; what follows is named (lines and the first in ASCII, bytes in binary)
// so a header that undercounts does not lose faces without a word.
TEST(Ply, DataPastTheHeaderCountsIsNamedInAWarning) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n";
  Result<PolyMesh> r = readPly(head + "3 0 2 3\n\n3 0 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.faceCount(), 1u);
  EXPECT_EQ(r.value.warnings, std::vector<std::string>{"ignored 2 lines of data past the header's counts (element "
                                                       "face 1, header line 7; first: line 15)"});
  // Extra values on the last line count as a line; trailing blanks are no data.
  r = readPly(head.substr(0, head.size() - 1) + " 9 9");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.warnings, std::vector<std::string>{"ignored 1 line of data past the header's counts (element "
                                                       "face 1, header line 7; first: line 14)"});
  r = readPly(head + "\n \t\r\n\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.warnings.empty());
  r = readPly(binaryPly(false) + "abc");
  ASSERT_TRUE(r.ok()) << r.status.message;
  expectThreeFaces(r.value);
  EXPECT_EQ(r.value.warnings, std::vector<std::string>{"ignored 3 bytes of data past the header's counts (element "
                                                       "edge 1, header line 11)"});
  EXPECT_TRUE(readPly(binaryPly(true)).value.warnings.empty());
}

TEST(Ply, FaceTexcoordsOfTheWrongLengthAreCountedInTheWarning) {
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                          "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 4 0 0 1 1\n";
  Result<PolyMesh> r = readPly(ply);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.cornerUV.empty());
  EXPECT_EQ(r.value.warnings, std::vector<std::string>{"UVs dropped: 1 of 2 face texcoord lists do not hold 2 values "
                                                       "per corner (first: face 1)"});
}

TEST(Obj, WarningsCountAndNameTheFirstLine) {
  Result<PolyMesh> r = readObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1 3 4\n"
                               "f 1 2 4\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.warnings, std::vector<std::string>{"UVs dropped: 2 of 3 faces have no vt indices (first: line 9)"});
  r = readObj("v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.warnings,
            std::vector<std::string>{"vertex colours dropped: 2 of 4 vertices have none (first: line 3)"});
  r = readObj("frobnicate 1 2 3\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.warnings,
            std::vector<std::string>{"ignored 1 line with unknown statements (first: line 1 'frobnicate')"});
}

TEST(ReadMesh, SniffsFormat) {
  Result<PolyMesh> ply = readMesh(binaryPly(true), "auto");
  ASSERT_TRUE(ply.ok()) << ply.status.message;
  EXPECT_EQ(ply.value.faceCount(), 3u);
  Result<PolyMesh> obj = readMesh("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n", "auto");
  ASSERT_TRUE(obj.ok());
  EXPECT_EQ(obj.value.faceCount(), 1u);
  EXPECT_EQ(readMesh("", "stl").status.code, StatusCode::InvalidArgument);
}

TEST(ReadMesh, TubegenRoundTrips) {
  tubegen::TubeSpec spec;
  spec.around = 8;
  spec.along = 5;
  spec.faces = tubegen::Faces::Mixed;
  const PolyMesh tube = tubegen::makeTube(spec);
  for (int format = 0; format < 3; ++format) {
    const std::string bytes = format == 0 ? tubegen::toObj(tube) : tubegen::toPly(tube, format == 2);
    Result<PolyMesh> r = readMesh(bytes, "auto");
    ASSERT_TRUE(r.ok()) << r.status.message;
    EXPECT_EQ(r.value.faceVerts, tube.faceVerts) << format;
    EXPECT_EQ(r.value.faceStart, tube.faceStart);
    ASSERT_EQ(r.value.positions.size(), tube.positions.size());
    for (size_t v = 0; v < tube.positions.size(); ++v) EXPECT_EQ(r.value.positions[v], tube.positions[v]) << format;
  }
}

TEST(MeshFromIndexed, TrianglesAndPolygons) {
  const float pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float uv[] = {0, 0, 1, 0, 1, 1, 0, 1};
  const uint32_t tri[] = {0, 1, 2, 0, 2, 3};
  Result<PolyMesh> r = meshFromIndexed(pos, 4, tri, 6, nullptr, 0, uv, nullptr);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.faceCount(), 2u);
  EXPECT_EQ(faceOf(r.value, 1), (std::vector<uint32_t>{0, 2, 3}));
  ASSERT_EQ(r.value.cornerUV.size(), 6u);
  EXPECT_EQ(r.value.cornerUV[5], Vec2(0, 1));

  const uint32_t quad[] = {0, 1, 2, 3};
  const uint32_t sizes[] = {4};
  r = meshFromIndexed(pos, 4, quad, 4, sizes, 1, nullptr, pos);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.faceSize(0), 4u);
  EXPECT_EQ(r.value.vertexColor[2], Vec3(1, 1, 0));

  const uint32_t bad[] = {0, 1, 7};
  EXPECT_EQ(meshFromIndexed(pos, 4, bad, 3, nullptr, 0, nullptr, nullptr).status.code, StatusCode::InvalidArgument);
  EXPECT_EQ(meshFromIndexed(pos, 4, tri, 5, nullptr, 0, nullptr, nullptr).status.code, StatusCode::InvalidArgument);
  const uint32_t wrongSizes[] = {3};
  EXPECT_EQ(meshFromIndexed(pos, 4, quad, 4, wrongSizes, 1, nullptr, nullptr).status.code, StatusCode::InvalidArgument);
}

TEST(Ply, EveryTruncationFails) {
  for (bool big : {false, true}) {
    const std::string full = binaryPly(big);
    for (size_t n = 0; n < full.size(); ++n) {
      const Result<PolyMesh> r = readPly(full.substr(0, n));
      EXPECT_EQ(r.status.code, StatusCode::ParseError) << n;
    }
  }
}

TEST(Readers, CorruptedBytesGiveStatusesNotCrashes) {
  // Flip bytes of valid files at many positions: every outcome is a value or a parse/empty status.
  tubegen::TubeSpec spec;
  spec.around = 5;
  spec.along = 3;
  const PolyMesh tube = tubegen::makeTube(spec);
  uint64_t state = 99;
  for (const std::string& good : {tubegen::toObj(tube), tubegen::toPly(tube, true), tubegen::toPly(tube, false)}) {
    for (int trial = 0; trial < 300; ++trial) {
      std::string bytes = good;
      for (int k = 0; k < 3; ++k) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        bytes[size_t(state >> 33) % bytes.size()] = char(state >> 24);
      }
      const Result<PolyMesh> r = readMesh(bytes, "auto");
      if (r.ok()) {
        for (uint32_t v : r.value.faceVerts) ASSERT_LT(v, r.value.vertexCount());
      } else {
        EXPECT_TRUE(r.status.code == StatusCode::ParseError || r.status.code == StatusCode::EmptyMesh)
            << toString(r.status.code) << " " << r.status.message;
      }
    }
  }
}

// The fast path of parseDecimal (≤ 15 digits, |exponent| ≤ 22) must agree bit for bit with a correctly
// rounded parser (glibc's strtod) on the kind of numbers DCC tools write.
TEST(ParseDecimal, FastPathMatchesStrtod) {
  hairtubes::Rng rng(7);
  for (int i = 0; i < 20000; ++i) {
    const int digits = 1 + int(rng.uniform() * 17);
    std::string s = rng.uniform() < 0.5 ? "-" : "";
    const int point = int(rng.uniform() * (digits + 1));
    for (int d = 0; d < digits; ++d) {
      if (d == point) s += d == 0 ? "0." : ".";
      s += char('0' + int(rng.uniform() * 10));
    }
    if (rng.uniform() < 0.3) s += "e" + std::to_string(int(rng.uniform() * 50) - 25);
    const std::optional<double> ours = hairtubes::parseDecimal(s);
    ASSERT_TRUE(ours.has_value()) << s;
    const double theirs = std::strtod(s.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&*ours, &theirs, sizeof theirs), 0) << s;
  }
}

// A PLY file named .obj: read as OBJ it would fail on some later line as "not an OBJ statement"; it says PLY.
TEST(Obj, APlyFileReadAsObjSaysItIsPly) {
  const std::string ply = tubegen::toPly(tubegen::makeCylinder(0.5, 2, 8, 4), /*binary=*/true);
  const Result<PolyMesh> r = readMesh(ply, "obj");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status.code, StatusCode::ParseError);
  EXPECT_EQ(r.status.message, "line 1: this is a PLY file (it starts with 'ply'), not an OBJ: open it as .ply");
  EXPECT_TRUE(readMesh(ply, "auto").ok());
  EXPECT_TRUE(readMesh("\xEF\xBB\xBF" + tubegen::toPly(tubegen::makeCylinder(0.5, 2, 8, 4), false), "auto").ok());
}

// The OBJ reader's numbers (its one-pass fast path for plain decimals, and parseDecimal behind it for the rest)
// agree bit for bit with glibc's correctly rounded strtod, on 120,000 tokens of every form a `v` line may hold:
// signs, leading zeros, up to 25 digits, a bare point at either end, exponents, subnormals, overflow, inf and nan.
TEST(Obj, VertexNumbersMatchStrtodBitForBit) {
  hairtubes::Rng rng(11);
  auto digitsOf = [&](int n) {
    std::string s;
    for (int d = 0; d < n; ++d) s += char('0' + int(rng.uniform() * 10));
    return s;
  };
  static const char* kFixed[] = {"0", "-0", "+0", "0.0", "-0.0", "00000", "0.", ".0", "-.5", "+5.", "1e-320",
                                 "4.9e-324", "2.4703282292062327e-324", "2.4703282292062328e-324", "1e-400",
                                 "-1e-400", "2.2250738585072011e-308", "2.2250738585072014e-308", "1.7976931348623157e308",
                                 "1.7976931348623159e308", "1e400", "-1e400", "9007199254740993", "999999999999999",
                                 "9999999999999999", "0.000000000000000000000001", "1234567890.1234567890123",
                                 "inf", "-inf", "+INF", "Infinity", "-infinity", "1E22", "1e23", "1e-22", "1e-23",
                                 "123456789012345e-22", "0.1", "0.3", "0.7", "-0.068514", "nan", "-nan", "NaN"};
  std::vector<std::string> tokens(std::begin(kFixed), std::end(kFixed));
  while (tokens.size() < 120000) {
    const double kind = rng.uniform();
    std::string s = rng.uniform() < 0.4 ? "-" : rng.uniform() < 0.05 ? "+" : "";
    if (kind < 0.5) {  // what DCC tools write: a few integer digits, 4–9 fraction digits
      s += digitsOf(1 + int(rng.uniform() * 3)) + "." + digitsOf(4 + int(rng.uniform() * 6));
    } else if (kind < 0.7) {  // many digits, maybe leading zeros, the point anywhere
      std::string d = std::string(size_t(rng.uniform() * 4), '0') + digitsOf(1 + int(rng.uniform() * 25));
      const size_t point = size_t(rng.uniform() * double(d.size() + 1));
      s += d.substr(0, point) + "." + d.substr(point);
      if (s.back() == '.' && s.size() == 1) s += "0";
    } else if (kind < 0.9) {  // an exponent, from subnormal to overflow
      s += digitsOf(1 + int(rng.uniform() * 17));
      if (rng.uniform() < 0.5) s.insert(s.size() - size_t(rng.uniform() * double(s.size() - (s[0] == '-' || s[0] == '+'))), ".");
      const int e = int(rng.uniform() * 700) - 350;
      s += (rng.uniform() < 0.5 ? "e" : "E") + std::string(e >= 0 && rng.uniform() < 0.3 ? "+" : "") + std::to_string(e);
    } else {  // integers, up to 20 digits
      s += digitsOf(1 + int(rng.uniform() * 20));
    }
    if (s == "-." || s == "+." || s == ".") continue;
    tokens.push_back(s);
  }
  while (tokens.size() % 3) tokens.push_back("1");
  std::string obj;
  for (size_t i = 0; i < tokens.size(); i += 3) {
    const char* seps[] = {" ", "  ", "\t"};
    obj += "v " + tokens[i] + seps[i % 3] + tokens[i + 1] + " " + tokens[i + 2] + (i % 7 == 0 ? " \r\n" : "\n");
  }
  // Again with the face first and no newline at the end: the last tokens run to the input's end.
  const Result<PolyMesh> atEnd = readMesh("f 1 2 3\n" + obj.substr(0, obj.size() - 1), "obj");
  obj += "f 1 2 3\n";
  const Result<PolyMesh> r = readMesh(obj, "obj");
  ASSERT_TRUE(r.ok()) << r.status.message;
  ASSERT_TRUE(atEnd.ok()) << atEnd.status.message;
  ASSERT_EQ(atEnd.value.positions.size(), r.value.positions.size());
  EXPECT_EQ(std::memcmp(atEnd.value.positions.data(), r.value.positions.data(), r.value.positions.size() * sizeof(Vec3)), 0);
  ASSERT_EQ(r.value.vertexCount(), tokens.size() / 3);
  size_t checked = 0;
  for (size_t i = 0; i < tokens.size(); ++i) {
    const double ours = r.value.positions[i / 3][int(i % 3)];
    const double theirs = std::strtod(tokens[i].c_str(), nullptr);
    if (std::isnan(theirs)) {
      EXPECT_TRUE(std::isnan(ours)) << tokens[i];
      continue;
    }
    ASSERT_EQ(std::memcmp(&ours, &theirs, sizeof theirs), 0) << tokens[i] << ": " << ours << " vs " << theirs;
    ++checked;
  }
  EXPECT_GT(checked, 100000u);
}
