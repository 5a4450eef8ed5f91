// Error messages that cannot break (issue 12): input bytes are quoted as escaped, valid UTF-8, so the status
// JSON can always be written and the line and the reason survive; a UTF-8 byte-order mark is accepted.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "hairtubes/io.h"
#include "hairtubes/quote.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

bool validUtf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8SequenceLength(s.substr(i));
    if (n == 0) return false;
    i += n;
  }
  return true;
}

// What the bindings send to JS: the default dump throws type_error.316 on invalid UTF-8.
void expectDumps(const std::string& message) {
  EXPECT_TRUE(validUtf8(message)) << message;
  EXPECT_NO_THROW(nlohmann::json({{"message", message}}).dump()) << message;
}

}  // namespace

TEST(Quote, KnownAnswers) {
  EXPECT_EQ(quoteInput("abc"), "abc");
  EXPECT_EQ(quoteInput("\xFF"), "\\xFF");
  EXPECT_EQ(quoteInput("a\tb\x7F"), "a\\x09b\\x7F");
  EXPECT_EQ(quoteInput("a\\b"), "a\\\\b");
  EXPECT_EQ(quoteInput("\xC3\xA9t\xC3\xA9"), "\xC3\xA9t\xC3\xA9");                       // été
  EXPECT_EQ(quoteInput("\xF0\x9F\x98\x80"), "\xF0\x9F\x98\x80");                           // U+1F600
  EXPECT_EQ(quoteInput("\xC0\xAF"), "\\xC0\\xAF");                                         // overlong '/'
  EXPECT_EQ(quoteInput("\xED\xA0\x80"), "\\xED\\xA0\\x80");                                // a surrogate
  EXPECT_EQ(quoteInput("\xF4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");                       // above U+10FFFF
  EXPECT_EQ(quoteInput("\xE2\x82"), "\\xE2\\x82");                                         // truncated €
  EXPECT_EQ(quoteInput(std::string("a\0b", 3)), "a\\x00b");
  // Cut at a character boundary: 20 × "é" (40 bytes) keeps 16 of them within 32 bytes, or 33.
  std::string e20;
  for (int i = 0; i < 20; ++i) e20 += "\xC3\xA9";
  std::string e16;
  for (int i = 0; i < 16; ++i) e16 += "\xC3\xA9";
  EXPECT_EQ(quoteInput(e20), e16 + "\xE2\x80\xA6");
  EXPECT_EQ(quoteInput(e20, 33), e16 + "\xE2\x80\xA6");
  EXPECT_EQ(quoteInput("x" + e20, 32), "x" + e16.substr(0, 30) + "\xE2\x80\xA6");
  EXPECT_EQ(quoteInput(std::string(32, 'a')), std::string(32, 'a'));
  EXPECT_EQ(quoteInput(std::string(33, 'a')), std::string(32, 'a') + "\xE2\x80\xA6");
}

TEST(Quote, AnyBytesGiveValidUtf8) {
  uint64_t state = 12;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string bytes(size_t(trial % 48), '\0');
    for (char& c : bytes) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      c = char(state >> 56);
    }
    const std::string q = quoteInput(bytes);
    ASSERT_TRUE(validUtf8(q)) << trial;
    ASSERT_LE(q.size(), 4 * 32 + 3u);
  }
}

// The reproducers of issue 12 (../shared/repro): the line and the reason survive.
TEST(Quote, ReaderMessagesKeepLineAndReason) {
  struct Case { std::string bytes, format, message; };
  std::string cut = "v 0 0 x";  // a number cut inside a UTF-8 character at byte 32
  for (int i = 0; i < 40; ++i) cut += "\xC3\xA9";
  cut += "\n";
  std::string cutQuoted = "x";
  for (int i = 0; i < 15; ++i) cutQuoted += "\xC3\xA9";
  const Case cases[] = {
      {"v 0 0 \xFF\n", "obj", "line 1: bad number '\\xFF'"},
      {cut, "obj", "line 1: bad number '" + cutQuoted + "\xE2\x80\xA6'"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 \xE9\n", "obj", "line 4: bad face index '\\xE9'"},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3/\xE9\n", "obj", "line 4: bad texture index '\\xE9'"},
      {"ply\n\xFF\n", "ply", "PLY header line 2: unknown keyword '\\xFF'"},
      {"ply\nformat \xC3(\n", "ply", "PLY header line 2: unknown format '\\xC3('"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty fl\xF0\x9F oat x\n", "ply",
       "PLY header line 4: unknown property type 'fl\\xF0\\x9F'"},
      {"ply\nformat ascii 1.0\nelement \xFE 1\nproperty float x\nend_header\nabc\n", "ply", "PLY \\xFE 0: unexpected end"},
      {"ply\nformat ascii 1.0\nelement \xFE 1\nproperty float x\nend_header\n", "ply",
       "PLY header line 3: element '\\xFE' count 1 does not fit"},
  };
  for (const Case& c : cases) {
    const Result<PolyMesh> r = readMesh(c.bytes, c.format);
    EXPECT_EQ(r.status.code, StatusCode::ParseError) << c.message;
    EXPECT_EQ(r.status.message.substr(0, c.message.size()), c.message);
    expectDumps(r.status.message);
  }
  const Result<PolyMesh> badFormat = readMesh("v 0 0 0\n", "o\xFF");
  EXPECT_EQ(badFormat.status.message, "unknown mesh format 'o\\xFF' (obj, ply or auto)");
}

TEST(Quote, CorruptedFilesGiveValidUtf8Messages) {
  tubegen::TubeSpec spec;
  spec.around = 5;
  spec.along = 3;
  const PolyMesh tube = tubegen::makeTube(spec);
  uint64_t state = 5;
  for (const std::string& good : {tubegen::toObj(tube), tubegen::toPly(tube, true), tubegen::toPly(tube, false)}) {
    for (int trial = 0; trial < 2000; ++trial) {
      std::string bytes = good;
      for (int k = 0; k < 4; ++k) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        bytes[size_t(state >> 33) % bytes.size()] = char(0x80 | (state >> 24));  // high bytes: invalid UTF-8
      }
      const Result<PolyMesh> r = readMesh(bytes, "auto");
      if (!r.ok()) {
        ASSERT_TRUE(validUtf8(r.status.message)) << r.status.message;
      }
    }
  }
}

TEST(Bom, ObjAndPlyStartingWithAByteOrderMarkRead) {
  tubegen::TubeSpec spec;
  spec.around = 6;
  spec.along = 4;
  const PolyMesh tube = tubegen::makeTube(spec);
  const std::string bom = "\xEF\xBB\xBF";
  for (const std::string& text : {tubegen::toObj(tube), tubegen::toPly(tube, false)}) {
    const Result<PolyMesh> plain = readMesh(text, "auto"), marked = readMesh(bom + text, "auto");
    ASSERT_TRUE(marked.ok()) << marked.status.message;
    EXPECT_EQ(marked.value.positions, plain.value.positions);
    EXPECT_EQ(marked.value.faceVerts, plain.value.faceVerts);
  }
  // A mark elsewhere is not one: line 2 is no OBJ statement.
  EXPECT_EQ(readObj("v 0 0 0\n" + bom + "v 1 0 0\n").status.message, "line 2: not an OBJ statement");
}

// Found by fuzz_ply (tests/fuzz/regressions/ply/): an element without properties and a count of 2^64 − 1 was
// "skipped" one empty element at a time.
TEST(Ply, AnElementWithoutPropertiesIsSkippedAtOnce) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement junk 18446744073709551615\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const Result<PolyMesh> r = readPly(ply);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value.faceCount(), 1u);
}
