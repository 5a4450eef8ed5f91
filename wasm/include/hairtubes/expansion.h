// A tube's strands as a few per-tube arrays and a record per strand (docs/method.md §12; issue 13): the data a
// GPU vertex shader expands into the same points the core writes, so a restyle need not move points at all.
//
// Point i of strand s, in the order the core computes it:
//   base   b_i = c_i + r·((1 − f)·O_{j0,i} + f·O_{j1,i} − c_i)   (O: ring strands, c: their axis; j0, j1, f from θ)
//          or O_{j,i} for a strand that is ring strand j; O and c are the strand's piece's (a fractured tube has a
//          piece per cell: its sub-tube's ring strands and axis);
//   t      arc length of b up to i over its whole length (closed strands: the closing segment counts);
//   width  rootWidth·taper(t), tabulated;
//   clump  p = b + w·(centre_{g,i} − b),  w = min(1, strength·pullProfile(t));
//   frizz  p += g·(n1(i)·N_i + n2(i)·B_i), g = frizzScale_i·frizzProfile(t), n1, n2 three harmonics each whose
//          weights and phases are bit fields of the strand's two 64-bit draws (style.cpp drawNoise).
// Strays (pushed and resampled) and outer strands whose inserted points were projected onto the mesh are not
// expanded: their points, t and width come as they are (explicit strands, a small share).
// expandStrand below is the reference: float arithmetic throughout, as a shader does it; tests hold it to the
// core's strands within 1e-5 of the groom's size.
#pragma once
#include <cstdint>
#include <vector>

#include "hairtubes/ramp.h"
#include "hairtubes/strands.h"
#include "hairtubes/style.h"

namespace hairtubes {

// Ramps over t are tables of kExpansionTableSteps + 1 values, linear between them (style.cpp's tables).
constexpr int kExpansionTableSteps = 1024;
constexpr int kExpansionHarmonics = 3;
constexpr int kExpansionPhaseSteps = 1024;  // frizz phases are multiples of 2π/1024

struct ExpansionRecord {  // 32 bytes per strand
  float r = 0, theta = 0;  // the blend's (r, θ)
  int32_t source = StrandBlend::kBlended;  // ring strand j ≥ 0, kBlended, or kExplicit
  uint32_t group = 0;                      // clump group (index into centres), low 24 bits; piece, top 8 bits
  uint32_t frizzBits[4] = {0, 0, 0, 0};    // the strand's two frizz draws, low word first
  static constexpr int32_t kExplicit = -3;  // points in TubeExpansion::explicitPositions
};
static_assert(sizeof(ExpansionRecord) == 32, "a record is 32 bytes");

struct TubeExpansion {
  int strands = 0, points = 0;  // S, P
  bool periodic = false;
  // Base: per piece 3 floats (exact integers): its n, the offset of its ring strands in ringStrands and of its
  // axis in axis; no pieces when the strands are not blends (cards: every strand explicit).
  std::vector<float> pieces;
  std::vector<float> ringStrands;  // per piece n × P × 3
  std::vector<float> axis;         // per piece P × 3: c_i
  std::vector<float> width;        // (steps + 1): rootWidth·taper(t) (closed strands: rootWidth·taper(0) all)
  // Style
  bool pull = false, frizz = false;
  float strength = 0;
  std::vector<float> profiles;     // (steps + 1) × 2: pull profile, frizz profile over t
  std::vector<float> centres;      // groups × P × 3: clump centre curves
  std::vector<float> frame;        // P × 6: N_i, B_i
  std::vector<float> frizzScale;   // P: amplitude × local radius
  std::vector<float> waves;        // P × 6: sin, cos of 2π(k+1)x_i, k = 0..2
  float fade[kExpansionHarmonics] = {0, 0, 0};
  // Per strand
  std::vector<ExpansionRecord> records;  // S
  std::vector<uint32_t> explicitStrands;  // strand indices, ascending
  std::vector<float> explicitPositions;   // per explicit strand P × 3, then
  std::vector<float> explicitT, explicitWidth;  // P each

  int pieceCount() const { return int(pieces.size() / 3); }
  size_t bytes() const;  // what the description holds (the transfer size of one tube)
};

// (cos, sin) of 2π·j/1024, j < 1024: the frizz phase table (the shader's uniform).
const std::vector<float>& expansionPhaseTable();

// Whether a strand set is described as blends: its StrandBlend is complete (a source, r, θ and piece for every
// strand; 1 to 256 pieces, each with its ring strands and axis, their offsets exact in a float). When it is not
// (cards, a fracture the blend does not cover), every strand of the set is explicit.
bool describableAsBlends(const StrandSet& in);

// The strands a description carries as explicit points, mask[s] = 1: the one rule shared by describeExpansion and
// the deferred style (StrandOutput::explicitOnly, which styles the positions of these strands only). Every strand
// of a set that is not describableAsBlends; otherwise the strands whose blend source is StrandBlend::kOwnPoints,
// the strays (`strays`, ascending, as chooseStrays gives them) and the strands whose clump group does not fit the
// record's 24 bits (`group`: per strand, or null when the style records no clump groups — no clump pull).
std::vector<char> explicitStrandMask(const StrandSet& in, const std::vector<int>& strays, const int* group);

// Describe a strand set and its styled output (what styleStrandsInto wrote for it with the same arguments).
// false when the set is not made of blends (StrandBlend empty: cards, fracture): then every strand is explicit,
// which `out` still describes correctly. `memo`: the set's memo (StrandOutput::keep), so the strays and clump
// groups are not computed again where its keys match (describeStyle); null computes them (the words are the
// same either way).
bool describeExpansion(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                       const Ramp& taper, const float* styledPositions, const float* styledT,
                       const float* styledWidth, TubeExpansion& out, const StyleMemo* memo = nullptr);

// What describing a set keeps between its descriptions (describeExpansionWords): the parts that change only with
// the set itself and a few params, each valid for the inputs it names. The set is named by the caller's tag (as
// StyleMemo::set: the same non-zero tag promises the same set).
struct ExpansionMemo {
  uint64_t set = 0;
  bool baseValid = false;              // of the set alone:
  bool blends = false;                 //   describableAsBlends
  std::vector<uint32_t> own;           //   the strands explicit by the set's own rule (kOwnPoints), ascending
  std::vector<float> pieces, ringStrands, axis;  // the blend sections
  bool widthValid = false;             // of rootWidth, taper (and the set's periodic flag):
  double rootWidth = 0;
  Ramp taper;
  std::vector<float> width;
  bool recordsValid = false;           // of the seed, the tube's stream and whether there is frizz:
  uint64_t seed = 0;
  int stream = 0;
  bool frizzDraws = false;
  int groupsOf = 0;  // the clump groups in the records are those of this clump count (0: none, no pull)
  std::vector<ExpansionRecord> records;  // r, θ, source, group (clump group | piece << 24), the frizz draws
  void clear() { *this = ExpansionMemo{}; }
};

// packExpansion of what describeExpansion gives with the same arguments, word for word, appended to `words`,
// without building the description: the sections that only change with the set (and the width table, and the
// records but for their clump groups and explicit marks) come from `kept` while its keys match (it is filled
// where they do not; null: nothing kept), the rest is written straight into the words. `set`: the caller's tag of
// `in` (0: kept is cleared, nothing reused).
void describeExpansionWords(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                            double rootWidth, const Ramp& taper, const float* styledPositions, const float* styledT,
                            const float* styledWidth, std::vector<uint32_t>& words, const StyleMemo* memo = nullptr,
                            ExpansionMemo* kept = nullptr, uint64_t set = 0);

// The description as little-endian 32-bit words, the form it crosses to JavaScript in (README "Expansion
// format"): a header of kExpansionHeaderWords — magic 'HTX1', S, P, pieces, flags (1 periodic, 2 pull, 4 frizz),
// E explicit strands, G clump groups, strength and fade[3] as float bits, then the length in words of each of the
// 14 sections — and the sections in the order of TubeExpansion's fields (records as 8 words each).
constexpr uint32_t kExpansionMagic = 0x31585448u;  // "HTX1"
constexpr int kExpansionSections = 14;
constexpr int kExpansionHeaderWords = 11 + kExpansionSections;
void packExpansion(const TubeExpansion& e, std::vector<uint32_t>& words);  // appends
// The inverse; false (and `e` unspecified) when the words are not a consistent description.
bool unpackExpansion(const uint32_t* words, size_t count, TubeExpansion& e);

// Point positions (P × 3), t and width (P) of strand s, from the description alone.
void expandStrand(const TubeExpansion& e, int s, float* positions, float* t, float* width);

}  // namespace hairtubes
