// A tube's strands as per-tube arrays and per-strand records, and the reference expander (expansion.h,
// docs/method.md §12). The expander is written as the vertex shader is: float arithmetic, one strand at a time,
// nothing but the description read.
#include "hairtubes/expansion.h"
#include "hairtubes/style.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>


namespace hairtubes {
namespace {

// The value of a table of kExpansionTableSteps + 1 nodes (stride values apart, from `first`) at t ∈ [0, 1].
float tableAt(const float* first, int stride, float t) {
  float x = t * float(kExpansionTableSteps);
  x = x > 0 ? x : 0.0f;  // NaN -> 0
  x = x < float(kExpansionTableSteps) ? x : float(kExpansionTableSteps);
  const int j = std::min(int(x), kExpansionTableSteps - 1);
  const float f = x - float(j);
  const float a = first[size_t(j) * stride], b = first[size_t(j + 1) * stride];
  return a + f * (b - a);
}

// One frizz noise (style.cpp drawNoise) from its 64 draw bits as two words: per harmonic k a weight
// fade_k·(0.5 + byte_k/256)/(k+1) and a 10-bit phase, normalised so the sum of weights is 1/√2.
void frizzNoise(const TubeExpansion& e, uint32_t lo, uint32_t hi, float a[kExpansionHarmonics],
                float b[kExpansionHarmonics]) {
  const std::vector<float>& phases = expansionPhaseTable();
  float w[kExpansionHarmonics], sum = 0;
  for (int k = 0; k < kExpansionHarmonics; ++k) {
    w[k] = e.fade[k] * (0.5f + float((lo >> (8 * k)) & 255u) * (1.0f / 256)) / float(k + 1);
    sum += w[k];
  }
  const float norm = 0.70710678f / sum;
  for (int k = 0; k < kExpansionHarmonics; ++k) {
    const uint32_t ph = (hi >> (22 - 10 * k)) & 1023u;  // bits 54–63, 44–53, 34–43 of the draw
    a[k] = norm * w[k] * phases[size_t(ph) * 2];
    b[k] = norm * w[k] * phases[size_t(ph) * 2 + 1];
  }
}

}  // namespace

size_t TubeExpansion::bytes() const {
  const size_t floats = pieces.size() + ringStrands.size() + axis.size() + width.size() + profiles.size() + centres.size() +
                        frame.size() + frizzScale.size() + waves.size() + explicitPositions.size() +
                        explicitT.size() + explicitWidth.size();
  return floats * sizeof(float) + records.size() * sizeof(ExpansionRecord) + explicitStrands.size() * 4;
}

const std::vector<float>& expansionPhaseTable() {
  static const std::vector<float> table = [] {
    const double* phases = frizzPhaseTable();  // the style stage's own, as floats
    return std::vector<float>(phases, phases + size_t(kExpansionPhaseSteps) * 2);
  }();
  return table;
}

bool describableAsBlends(const StrandSet& in) {
  const int S = std::max(0, in.strands), P = std::max(0, in.pointsPerStrand);
  const StrandBlend& b = in.blend;
  bool blends = !b.pieces.empty() && b.pieces.size() <= 256 && b.source.size() == size_t(S) &&
                b.r.size() == size_t(S) && b.theta.size() == size_t(S) && b.piece.size() == size_t(S);
  size_t ringFloats = 0;
  for (const StrandBlend::Piece& piece : b.pieces) {
    blends = blends && piece.ringSamples > 0 && piece.ringStrands.size() == size_t(piece.ringSamples) * P * 3 &&
             piece.axis.size() == size_t(P) * 3;
    ringFloats += piece.ringStrands.size();
  }
  blends = blends && ringFloats < (size_t(1) << 24);  // offsets are exact in a float
  for (size_t s = 0; blends && s < size_t(S); ++s) blends = b.piece[s] < b.pieces.size();
  return blends;
}

std::vector<char> explicitStrandMask(const StrandSet& in, const std::vector<int>& strays, const int* group) {
  const int S = std::max(0, in.strands);
  if (!describableAsBlends(in)) return std::vector<char>(size_t(S), 1);
  std::vector<char> mask(size_t(S), 0);
  for (int s = 0; s < S; ++s) {
    if (in.blend.source[size_t(s)] == StrandBlend::kOwnPoints) mask[size_t(s)] = 1;
    if (group && uint32_t(group[s]) >= (1u << 24)) mask[size_t(s)] = 1;  // more clump groups than the word holds
  }
  for (int s : strays)
    if (s >= 0 && s < S) mask[size_t(s)] = 1;
  return mask;
}

namespace {

// The blend sections of a description (TubeExpansion::pieces, ringStrands, axis), appended: per piece its n and
// where its ring strands and axis start, then the ring strands and axis themselves.
void appendBlendSections(const StrandBlend& b, std::vector<float>& pieces, std::vector<float>& ringStrands,
                         std::vector<float>& axis) {
  size_t ringFloats = 0;
  for (const StrandBlend::Piece& piece : b.pieces) ringFloats += piece.ringStrands.size();
  ringStrands.reserve(ringStrands.size() + ringFloats);
  for (const StrandBlend::Piece& piece : b.pieces) {
    pieces.push_back(float(piece.ringSamples));
    pieces.push_back(float(ringStrands.size()));
    pieces.push_back(float(axis.size()));
    ringStrands.insert(ringStrands.end(), piece.ringStrands.begin(), piece.ringStrands.end());
    axis.insert(axis.end(), piece.axis.begin(), piece.axis.end());
  }
}

}  // namespace

bool describeExpansion(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                       const Ramp& taper, const float* styledPositions, const float* styledT,
                       const float* styledWidth, TubeExpansion& out, const StyleMemo* memo) {
  out = TubeExpansion{};
  const int S = std::max(0, in.strands), P = std::max(0, in.pointsPerStrand);
  out.strands = S;
  out.points = P;
  out.periodic = S > 0 && in.flags.size() == size_t(S) && (in.flags[0] & kStrandPeriodic) != 0;
  const StrandBlend& b = in.blend;
  const bool blends = describableAsBlends(in);
  out.records.resize(size_t(S));
  std::vector<char> isExplicit;
  if (blends) {
    out.axis.reserve(b.pieces.size() * size_t(P) * 3);
    appendBlendSections(b, out.pieces, out.ringStrands, out.axis);
    out.width.resize(kExpansionTableSteps + 1);
    const float constantWidth = float(rootWidth * taper.eval(0.0));
    for (int j = 0; j <= kExpansionTableSteps; ++j)
      out.width[size_t(j)] = out.periodic ? constantWidth : float(rootWidth * taper.eval(double(j) / kExpansionTableSteps));
    for (int s = 0; s < S; ++s) {
      ExpansionRecord& rec = out.records[size_t(s)];
      rec.r = b.r[size_t(s)];
      rec.theta = b.theta[size_t(s)];
      rec.source = b.source[size_t(s)];
    }
    const std::vector<int> strays = describeStyle(in, style, seed, tubeId, out, memo);  // groups (pull), draws
    std::vector<int> group;
    if (out.pull) {
      group.resize(size_t(S));
      for (int s = 0; s < S; ++s) group[size_t(s)] = int(out.records[size_t(s)].group);
    }
    isExplicit = explicitStrandMask(in, strays, out.pull ? group.data() : nullptr);
    for (int s = 0; s < S; ++s) {
      ExpansionRecord& rec = out.records[size_t(s)];
      rec.group = (rec.group & 0xFFFFFFu) | (b.piece[size_t(s)] << 24);
    }
  } else {
    isExplicit = explicitStrandMask(in, {}, nullptr);  // every strand
  }
  for (int s = 0; s < S; ++s) {
    if (!isExplicit[size_t(s)]) continue;
    out.records[size_t(s)].source = ExpansionRecord::kExplicit;
    out.explicitStrands.push_back(uint32_t(s));
    const size_t at = size_t(s) * P;
    out.explicitPositions.insert(out.explicitPositions.end(), styledPositions + at * 3, styledPositions + (at + P) * 3);
    out.explicitT.insert(out.explicitT.end(), styledT + at, styledT + at + P);
    out.explicitWidth.insert(out.explicitWidth.end(), styledWidth + at, styledWidth + at + P);
  }
  return blends;
}

namespace {

bool sameRamp(const Ramp& a, const Ramp& b) { return a.interp == b.interp && a.keys == b.keys; }

// n 32-bit words of `from` at `to`; the next place.
uint32_t* putWords(uint32_t* to, const void* from, size_t n) {
  if (n) std::memcpy(to, from, n * 4);
  return to + n;
}

// The set's own part of `kept` (ExpansionMemo::baseValid), as describeExpansion builds it.
void keepBase(const StrandSet& in, ExpansionMemo& kept) {
  kept.baseValid = false;
  kept.blends = describableAsBlends(in);
  kept.own.clear();
  kept.pieces.clear();
  kept.ringStrands.clear();
  kept.axis.clear();
  if (kept.blends) {
    const StrandBlend& b = in.blend;
    const int S = std::max(0, in.strands);
    for (int s = 0; s < S; ++s)
      if (b.source[size_t(s)] == StrandBlend::kOwnPoints) kept.own.push_back(uint32_t(s));
    appendBlendSections(b, kept.pieces, kept.ringStrands, kept.axis);
  }
  kept.baseValid = true;
}

}  // namespace

void describeExpansionWords(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                            double rootWidth, const Ramp& taper, const float* styledPositions, const float* styledT,
                            const float* styledWidth, std::vector<uint32_t>& words, const StyleMemo* memo,
                            ExpansionMemo* kept, uint64_t set) {
  ExpansionMemo local;
  ExpansionMemo& k = kept ? *kept : local;
  if (set == 0 || k.set != set) {
    k.clear();
    k.set = set;
  }
  if (!k.baseValid) keepBase(in, k);
  if (!k.blends) {  // every strand explicit (cards, a fracture the blend does not cover): the plain way
    TubeExpansion e;
    describeExpansion(in, style, seed, tubeId, rootWidth, taper, styledPositions, styledT, styledWidth, e, memo);
    packExpansion(e, words);
    return;
  }
  const int S = std::max(0, in.strands), P = std::max(0, in.pointsPerStrand);
  const bool periodic = S > 0 && in.flags.size() == size_t(S) && (in.flags[0] & kStrandPeriodic) != 0;
  if (!k.widthValid || k.rootWidth != rootWidth || !sameRamp(k.taper, taper) ||
      k.width.size() != size_t(kExpansionTableSteps + 1)) {
    k.widthValid = false;
    k.width.resize(kExpansionTableSteps + 1);
    const float constantWidth = float(rootWidth * taper.eval(0.0));
    for (int j = 0; j <= kExpansionTableSteps; ++j)
      k.width[size_t(j)] = periodic ? constantWidth : float(rootWidth * taper.eval(double(j) / kExpansionTableSteps));
    k.rootWidth = rootWidth;
    k.taper = taper;
    k.widthValid = true;
  }
  // The style's tables (the records are written below), its strays and clump groups.
  TubeExpansion e;
  std::vector<int> ownGroup;
  const std::vector<int>* group = nullptr;
  const std::vector<int> strays = describeStyleTables(in, style, seed, tubeId, e, memo, ownGroup, group);
  if (!e.pull) group = nullptr;
  const int groupsOf = group ? style.clump.count : 0;  // the clump groups are those of (set, count, seed, tube)
  if (!k.recordsValid || k.seed != seed || k.stream != tubeId || k.frizzDraws != e.frizz ||
      k.records.size() != size_t(S)) {
    k.recordsValid = false;
    const StrandBlend& b = in.blend;
    k.records.assign(size_t(S), ExpansionRecord{});
    for (int s = 0; s < S; ++s) {
      ExpansionRecord& rec = k.records[size_t(s)];
      rec.r = b.r[size_t(s)];
      rec.theta = b.theta[size_t(s)];
      rec.source = b.source[size_t(s)];
      rec.group = b.piece[size_t(s)] << 24;
    }
    if (e.frizz) describeFrizzDraws(seed, tubeId, S, k.records.data());
    k.seed = seed;
    k.stream = tubeId;
    k.frizzDraws = e.frizz;
    k.groupsOf = 0;
    k.recordsValid = true;
  }
  if (k.groupsOf != groupsOf) {  // each strand's clump group in the low 24 bits (the piece is in the top 8)
    for (int s = 0; s < S; ++s) {
      uint32_t& g = k.records[size_t(s)].group;
      g = (g & 0xFF000000u) | (group ? uint32_t((*group)[size_t(s)]) & 0xFFFFFFu : 0u);
    }
    k.groupsOf = groupsOf;
  }
  // The explicit strands (explicitStrandMask): the set's own, the strays and (more groups than 24 bits hold)
  // the strands of the groups past them.
  const size_t G = e.pull && P > 0 ? e.centres.size() / (size_t(P) * 3) : 0;
  std::vector<uint32_t> explicitStrands;
  if (G > (size_t(1) << 24)) {
    const std::vector<char> mask = explicitStrandMask(in, strays, group ? group->data() : nullptr);
    for (int s = 0; s < S; ++s)
      if (mask[size_t(s)]) explicitStrands.push_back(uint32_t(s));
  } else {
    explicitStrands.reserve(k.own.size() + strays.size());
    size_t a = 0, c = 0;  // both ascending: merged, each strand once
    while (a < k.own.size() || c < strays.size()) {
      uint32_t next;
      if (c == strays.size() || (a < k.own.size() && int64_t(k.own[a]) <= int64_t(strays[c]))) {
        next = k.own[a++];
      } else {
        const int v = strays[c++];
        if (v < 0 || v >= S) continue;
        next = uint32_t(v);
      }
      if (explicitStrands.empty() || explicitStrands.back() != next) explicitStrands.push_back(next);
    }
  }
  const size_t E = explicitStrands.size();
  const size_t lengths[kExpansionSections] = {
      k.pieces.size(), k.ringStrands.size(), k.axis.size(), k.width.size(), e.profiles.size(), e.centres.size(),
      e.frame.size(), e.frizzScale.size(), e.waves.size(), size_t(S) * 8, E, E * size_t(P) * 3, E * size_t(P),
      E * size_t(P)};
  size_t total = kExpansionHeaderWords;
  for (size_t n : lengths) total += n;
  const size_t start = words.size();
  words.resize(start + total);
  uint32_t* h = &words[start];
  std::fill(h, h + kExpansionHeaderWords, 0u);
  h[0] = kExpansionMagic;
  h[1] = uint32_t(S);
  h[2] = uint32_t(P);
  h[3] = uint32_t(k.pieces.size() / 3);
  h[4] = (periodic ? 1u : 0u) | (e.pull ? 2u : 0u) | (e.frizz ? 4u : 0u);
  h[5] = uint32_t(E);
  h[6] = P > 0 ? uint32_t(e.centres.size() / (size_t(P) * 3)) : 0u;
  std::memcpy(&h[7], &e.strength, 4);
  for (int j = 0; j < kExpansionHarmonics; ++j) std::memcpy(&h[8 + j], &e.fade[j], 4);
  for (int j = 0; j < kExpansionSections; ++j) h[11 + j] = uint32_t(lengths[j]);
  uint32_t* w = h + kExpansionHeaderWords;
  w = putWords(w, k.pieces.data(), k.pieces.size());
  w = putWords(w, k.ringStrands.data(), k.ringStrands.size());
  w = putWords(w, k.axis.data(), k.axis.size());
  w = putWords(w, k.width.data(), k.width.size());
  w = putWords(w, e.profiles.data(), e.profiles.size());
  w = putWords(w, e.centres.data(), e.centres.size());
  w = putWords(w, e.frame.data(), e.frame.size());
  w = putWords(w, e.frizzScale.data(), e.frizzScale.size());
  w = putWords(w, e.waves.data(), e.waves.size());
  // The records: the kept ones, then the explicit mark in word 2 (source).
  static_assert(offsetof(ExpansionRecord, source) == 8, "record words");
  uint32_t* records = w;
  w = putWords(w, k.records.data(), size_t(S) * 8);
  const uint32_t explicitSource = uint32_t(ExpansionRecord::kExplicit);
  for (uint32_t s : explicitStrands) records[size_t(s) * 8 + 2] = explicitSource;
  w = putWords(w, explicitStrands.data(), E);
  for (uint32_t s : explicitStrands) w = putWords(w, styledPositions + size_t(s) * P * 3, size_t(P) * 3);
  for (uint32_t s : explicitStrands) w = putWords(w, styledT + size_t(s) * P, size_t(P));
  for (uint32_t s : explicitStrands) w = putWords(w, styledWidth + size_t(s) * P, size_t(P));
}

namespace {
template <class T>
void appendWords(std::vector<uint32_t>& w, const std::vector<T>& v) {
  static_assert(sizeof(T) % 4 == 0, "32-bit words");
  const size_t at = w.size(), n = v.size() * (sizeof(T) / 4);
  w.resize(at + n);
  if (n) std::memcpy(&w[at], v.data(), n * 4);
}
template <class T>
bool readWords(const uint32_t*& p, const uint32_t* end, uint32_t length, std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>, "read as raw words");
  if (length % (sizeof(T) / 4) != 0 || uint64_t(end - p) < length) return false;
  v.resize(length / (sizeof(T) / 4));
  if (length) std::memcpy(static_cast<void*>(v.data()), p, size_t(length) * 4);
  p += length;
  return true;
}
uint32_t floatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
float bitsFloat(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
}  // namespace

void packExpansion(const TubeExpansion& e, std::vector<uint32_t>& w) {
  const size_t start = w.size();
  w.resize(start + kExpansionHeaderWords, 0u);
  uint32_t* h = &w[start];
  h[0] = kExpansionMagic;
  h[1] = uint32_t(e.strands);
  h[2] = uint32_t(e.points);
  h[3] = uint32_t(e.pieceCount());
  h[4] = (e.periodic ? 1u : 0u) | (e.pull ? 2u : 0u) | (e.frizz ? 4u : 0u);
  h[5] = uint32_t(e.explicitStrands.size());
  h[6] = e.points > 0 ? uint32_t(e.centres.size() / (size_t(e.points) * 3)) : 0u;
  h[7] = floatBits(e.strength);
  for (int k = 0; k < kExpansionHarmonics; ++k) h[8 + k] = floatBits(e.fade[k]);
  const size_t lengths[kExpansionSections] = {e.pieces.size(), e.ringStrands.size(), e.axis.size(), e.width.size(), e.profiles.size(),
                              e.centres.size(), e.frame.size(), e.frizzScale.size(), e.waves.size(),
                              e.records.size() * 8, e.explicitStrands.size(), e.explicitPositions.size(),
                              e.explicitT.size(), e.explicitWidth.size()};
  for (int k = 0; k < kExpansionSections; ++k) h[11 + k] = uint32_t(lengths[k]);
  appendWords(w, e.pieces);
  appendWords(w, e.ringStrands);
  appendWords(w, e.axis);
  appendWords(w, e.width);
  appendWords(w, e.profiles);
  appendWords(w, e.centres);
  appendWords(w, e.frame);
  appendWords(w, e.frizzScale);
  appendWords(w, e.waves);
  appendWords(w, e.records);
  appendWords(w, e.explicitStrands);
  appendWords(w, e.explicitPositions);
  appendWords(w, e.explicitT);
  appendWords(w, e.explicitWidth);
}

bool unpackExpansion(const uint32_t* words, size_t count, TubeExpansion& e) {
  if (count < size_t(kExpansionHeaderWords) || words[0] != kExpansionMagic) return false;
  const uint32_t* h = words;
  e = TubeExpansion{};
  e.strands = int(h[1]);
  e.points = int(h[2]);
  e.periodic = (h[4] & 1u) != 0;
  e.pull = (h[4] & 2u) != 0;
  e.frizz = (h[4] & 4u) != 0;
  e.strength = bitsFloat(h[7]);
  for (int k = 0; k < kExpansionHarmonics; ++k) e.fade[k] = bitsFloat(h[8 + k]);
  const uint32_t* p = words + kExpansionHeaderWords;
  const uint32_t* end = words + count;
  const bool ok = readWords(p, end, h[11], e.pieces) && readWords(p, end, h[12], e.ringStrands) &&
                  readWords(p, end, h[13], e.axis) && readWords(p, end, h[14], e.width) &&
                  readWords(p, end, h[15], e.profiles) && readWords(p, end, h[16], e.centres) &&
                  readWords(p, end, h[17], e.frame) && readWords(p, end, h[18], e.frizzScale) &&
                  readWords(p, end, h[19], e.waves) && readWords(p, end, h[20], e.records) &&
                  readWords(p, end, h[21], e.explicitStrands) && readWords(p, end, h[22], e.explicitPositions) &&
                  readWords(p, end, h[23], e.explicitT) && readWords(p, end, h[24], e.explicitWidth);
  const size_t S = size_t(e.strands), P = size_t(e.points), E = e.explicitStrands.size();
  return ok && p == end && e.records.size() == S && h[5] == E && e.pieces.size() == size_t(h[3]) * 3 && e.explicitPositions.size() == E * P * 3 &&
         e.explicitT.size() == E * P && e.explicitWidth.size() == E * P;
}

void expandStrand(const TubeExpansion& e, int s, float* positions, float* t, float* width) {
  const int P = e.points;
  const ExpansionRecord& rec = e.records[size_t(s)];
  if (rec.source == ExpansionRecord::kExplicit) {
    const size_t k = size_t(std::lower_bound(e.explicitStrands.begin(), e.explicitStrands.end(), uint32_t(s)) -
                            e.explicitStrands.begin());
    std::memcpy(positions, &e.explicitPositions[k * P * 3], size_t(P) * 3 * sizeof(float));
    std::memcpy(t, &e.explicitT[k * P], size_t(P) * sizeof(float));
    std::memcpy(width, &e.explicitWidth[k * P], size_t(P) * sizeof(float));
    return;
  }
  // Base points, from the strand's piece.
  const size_t piece = size_t(rec.group >> 24) * 3;
  const int n = int(e.pieces[piece]);
  const float* ring = &e.ringStrands[size_t(e.pieces[piece + 1])];
  const float* axis = &e.axis[size_t(e.pieces[piece + 2])];
  if (rec.source >= 0) {
    std::memcpy(positions, ring + size_t(rec.source) * P * 3, size_t(P) * 3 * sizeof(float));
  } else {
    const float a = rec.theta * (float(n) / 6.2831853f);
    const float fl = std::floor(a);
    const float f = a - fl, g = 1.0f - f;
    const int j0 = ((int(fl) % n) + n) % n, j1 = (j0 + 1) % n;
    const float* o0 = ring + size_t(j0) * P * 3;
    const float* o1 = ring + size_t(j1) * P * 3;
    for (int k = 0; k < 3 * P; ++k) {
      const float c = axis[k];
      positions[k] = c + rec.r * ((g * o0[k] + f * o1[k]) - c);
    }
  }
  // t by arc length of the base points, width from t.
  float total = 0;
  t[0] = 0;
  for (int i = 1; i < P; ++i) {
    const float dx = positions[3 * i] - positions[3 * i - 3], dy = positions[3 * i + 1] - positions[3 * i - 2],
                dz = positions[3 * i + 2] - positions[3 * i - 1];
    total += std::sqrt(dx * dx + dy * dy + dz * dz);
    t[i] = total;
  }
  if (e.periodic && P > 1) {
    const float dx = positions[0] - positions[3 * P - 3], dy = positions[1] - positions[3 * P - 2],
                dz = positions[2] - positions[3 * P - 1];
    total += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  for (int i = 0; i < P; ++i) {
    float ti = P == 1 ? 0.0f : (total > 0 ? std::min(1.0f, t[i] / total) : float(i) / float(P - 1));
    if (e.periodic) ti = std::min(ti, 0.99999994f);
    else if (i == P - 1 && P > 1) ti = 1.0f;
    t[i] = ti;
    width[i] = tableAt(e.width.data(), 1, ti);
  }
  if (!e.pull && !e.frizz) return;
  // Style: the clump pull, then the frizz offset in the axis frame.
  float na[kExpansionHarmonics] = {0, 0, 0}, nb[kExpansionHarmonics] = {0, 0, 0};
  float ma[kExpansionHarmonics] = {0, 0, 0}, mb[kExpansionHarmonics] = {0, 0, 0};
  if (e.frizz) {
    frizzNoise(e, rec.frizzBits[0], rec.frizzBits[1], na, nb);
    frizzNoise(e, rec.frizzBits[2], rec.frizzBits[3], ma, mb);
  }
  const float* centre = e.pull ? &e.centres[size_t(rec.group & 0xFFFFFFu) * P * 3] : nullptr;
  for (int i = 0; i < P; ++i) {
    float* p = positions + 3 * i;
    if (e.pull) {
      const float w = std::min(1.0f, e.strength * tableAt(e.profiles.data(), 2, t[i]));
      for (int c = 0; c < 3; ++c) p[c] += w * (centre[3 * i + c] - p[c]);
    }
    if (e.frizz) {
      const float g = e.frizzScale[size_t(i)] * tableAt(e.profiles.data() + 1, 2, t[i]);
      const float* row = &e.waves[size_t(i) * 2 * kExpansionHarmonics];
      float n1 = 0, n2 = 0;
      for (int k = 0; k < kExpansionHarmonics; ++k) {
        n1 += na[k] * row[2 * k] + nb[k] * row[2 * k + 1];
        n2 += ma[k] * row[2 * k] + mb[k] * row[2 * k + 1];
      }
      const float* fr = &e.frame[size_t(i) * 6];
      for (int c = 0; c < 3; ++c) p[c] += g * n1 * fr[c] + g * n2 * fr[3 + c];
    }
  }
}

}  // namespace hairtubes
