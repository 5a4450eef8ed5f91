// Style: clumping, frizz (scraggle) and strays on top of a tube's strands (docs/method.md §9, paper §3). Seeded and
// cheap: it reads a built StrandSet and writes styled positions, t, width, flags and clump ids — so a style
// slider never rebuilds strands, rings or the field. Order: clump, then frizz, then strays.
//
// Units: amplitudes are fractions of the tube's local radius (StrandSet::axisRadius at that point), so one style
// suits thin and thick locks alike. t is the strand's arc-length fraction as built. The profiles over t are
// tabulated per tube (1024 intervals, linear between them; exact at t = 0 and 1).
//
// Clumping: `count` centres in the unit disc (a sunflower with a seeded rotation, clumpCentres); a strand joins
// the one nearest its (r, θ) among strands of its own fracture cell (in.clump), and is pulled toward the mean of
// its clump's input points by min(1, strength·profile(t)).
// Frizz: offset g·(n1·N + n2·B) with g = amplitude·R·profile(t), (N, B) the rotation-minimising frame of the
// axis per point index, n1, n2 per-strand sums of three harmonics of period 1 in x = frequency·i/(P−1) (random
// phases and weights; harmonics past half the Nyquist rate of the point order fade out), scaled so
// |(n1, n2)| ≤ 1: the offset is ⟂ the axis and never longer than g.
// Strays: each gets an amplitude factor in [0.5, 1.5), a length u and two wobbles (two periods per strand);
// it moves by amount·factor·R·t²·(radial·(1 + noise·m1) + noise·m2·(T × radial)), radial = away from the axis in
// its normal plane, measured on the clumped curve before frizz (the frame normal turned by θ for strands on
// the axis). With length ≠ 0 it is then resampled to λ = max(0.05, 1 + length·u) times its arc length (straight
// on past the tip when λ > 1), and its t (arc fraction) and width = rootWidth·taper(t) are recomputed.
//
// Randomness: strays are chosen from one u per strand drawn in index order (a stream of seed, tube); everything
// else comes from per-strand streams of (seed, tube, purpose, strand). So no effect's settings move another's
// draws: the stray choice never changes with frizz or clumping.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "hairtubes/ramp.h"
#include "hairtubes/strands.h"

namespace hairtubes {

struct ClumpParams {
  int count = 0;                   // clumps per tube (or per fracture cell); 0 = off
  double strength = 0.5;           // pull toward the clump centre at profile = 1 (1 = onto the centre)
  Ramp profile{{{0.0, 0.0}, {1.0, 1.0}}, Ramp::Interp::Smooth};  // strength multiplier over t
};

struct FrizzParams {               // "scraggle": periodic noise along each strand
  double amplitude = 0;            // × local radius; 0 = off
  double frequency = 6;            // periods per strand, along the point order
  Ramp profile{{{0.0, 0.0}, {0.3, 0.6}, {1.0, 1.0}}, Ramp::Interp::Smooth};  // amplitude multiplier over t
};

struct StrayParams {
  double percent = 0;              // of the tube's strands (count = round(percent/100 · S)); 0 = off
  Ramp distribution{{{0.0, 0.05}, {0.7, 0.3}, {1.0, 1.0}}, Ramp::Interp::Linear};  // selection weight over r
  double amount = 0.6;             // push away from the axis at the tip, × local radius
  double noise = 0.3;              // 0 = smooth arcs, 1 = as much wobble as push
  double length = 0.0;             // length change: each stray's length × (1 + length·u), u ∈ [0,1) seeded
};

struct StyleParams {
  ClumpParams clump;
  FrizzParams frizz;
  StrayParams strays;
  bool active() const { return clump.count > 0 || frizz.amplitude > 0 || strays.percent > 0; }
};

// One strand's Efraimidis–Spirakis candidate of the stray choice (chooseStrays): its key log(u)/w (u itself when
// its weight w is 0 or not finite, ranked after every weighted one).
struct StrayCandidate {
  double key = 0;
  int index = 0;
  bool weighted = false;
};

// What styling a strand set computed that depends on few of the style's inputs: its strays and its clump groups
// with their centre curves, the two costs of a restyle and of describing it (assignClumps and chooseStrays were
// ~50 % of a deferred restyle of the sample and its descriptions). Each part is keyed by exactly what it was
// computed from besides the set itself (the set is named by `set`, the caller's tag, StrandOutput::set):
//   strays: seed, tube stream, strays.distribution and the stray count round(percent/100 · S) — not the other
//           effects (a frizz or clump change keeps them); the candidates need no count (a percent change only
//           picks again among them);
//   clumps: seed, tube stream and clump.count — not the strength or profile (a strength change keeps them).
// styleStrandsInto reads a part whose key matches instead of computing it, and fills the memo StrandOutput::keep
// points to; describeExpansion reads it (describeStyle checks the keys itself). Reusing it gives exactly the
// results computing them again would (they are the same functions of the same inputs).
struct StyleMemo {
  uint64_t set = 0;  // the strand set's tag (StrandOutput::set) it was made from; 0: none (never reused)
  struct Strays {
    bool candidatesValid = false;  // `candidates` are those of (seed, stream, distribution)
    uint64_t seed = 0;
    int stream = 0;
    Ramp distribution;
    std::vector<StrayCandidate> candidates;  // every strand's, in the order the last choice left them:
    long long partitioned = 0;               // its first `partitioned` are the best ones (0: not known)
    bool chosenValid = false;  // `chosen` is the choice of `count` strands among the candidates
    long long count = 0;
    std::vector<int> chosen;  // ascending, as chooseStrays gives them
  } strays;
  struct Clumps {
    bool valid = false;  // of (seed, stream, count)
    uint64_t seed = 0;
    int stream = 0;
    int count = 0;                // the clump count (> 0) the groups were assigned with
    std::vector<uint32_t> index;  // per strand: its clump within its cell (0..count−1)
    std::vector<int> group;       // per strand: its clump group (cell, clump) in order of first appearance
    int groups = 0;
    // per group: the x, y and z lanes (P each) of its members' mean input points, when `centred`. The pipeline's
    // labelling pass needs the groups only; the pull, styling a set when it is read, sums the centres then, while
    // the set's points are in cache (one pass over the groom's points fewer).
    bool centred = false;
    std::vector<double> centre;
  } clumps;
  // The strays' push away from the axis (§9), kept for a few strays (at most one strand in 20): a stray's depends
  // on its shape draws (seed, stream), strays.amount and .noise and its clumped curve (the pull's clump groups,
  // strength and clump.profile), not on the frizz nor on the other strays, so a frizz restyle adds it instead of
  // computing it, and a stray percent change computes only the new strays'.
  struct StrayPush {
    bool valid = false;
    uint64_t seed = 0;
    int stream = 0, points = 0;
    std::vector<int> strays;
    double amount = 0, noise = 0;
    bool pull = false;  // the curve was clumped with:
    int clumps = 0;
    double strength = 0;
    Ramp clumpProfile;
    std::vector<double> push;  // per stray (in `strays` order): the x, y and z lanes (P each) it adds
    std::vector<char> pushed;  // per stray: whether it adds anything (amount·factor ≠ 0)
  } strayPush;
  // The set's axis frame per point index (its own data only): the axis, T, N, B and radius lanes.
  bool frameValid = false;
  std::vector<double> frame;
  // The strands explicit by the set's own rule (explicitStrandMask): every one when it is not made of blends
  // (blends false), else those of their own points (`own`, ascending).
  bool ownValid = false, blends = false;
  std::vector<int> own;
  void clear() {
    StyleMemo fresh;
    std::swap(*this, fresh);
  }
  // Strays off: their candidates and pushes are not held (at 5 % of 400,000 strands of 32 points, 21 MB); made
  // again when strays come back on.
  // Called on every read of a set with strays off: nothing is reset (nor a Ramp made) once nothing is held.
  void releaseStrays() {
    if (strays.candidates.capacity() == 0 && strays.chosen.capacity() == 0 && strayPush.push.capacity() == 0 &&
        strayPush.strays.capacity() == 0 && strayPush.pushed.capacity() == 0)
      return;
    strays = Strays{};
    strayPush = StrayPush{};
  }
};

// Where the styled strand goes: arrays sized like the input set (positions S·P·3, t and width S·P, flags and
// clump S). The pipeline points the labels into its strand buffers and the points into the one set's scratch a read
// styles into (Pipeline::pointSpan).
struct StrandOutput {
  float* positions = nullptr;
  float* t = nullptr;
  float* width = nullptr;
  uint32_t* flags = nullptr;
  uint32_t* clump = nullptr;
  // false: t and width already hold the input's (or are the input's own arrays, as the pipeline passes them), so
  // they are not copied again; only strays that change length write there, and then the caller passes true.
  bool copyTimes = true;
  // true: positions, t and width are written only for the strands a description carries as explicit points
  // (explicitStrandMask, expansion.h: strays, own-point strands, every strand of a set not made of blends); every
  // other strand's are left as they were, neither styled nor copied. flags and clump are written as always. For a
  // preview that expands the rest from the description on the GPU (the pipeline's setStyleDeferred).
  bool explicitOnly = false;
  // true: flags and clump only (the stray choice and clump groups, kept in `keep`); positions, t and width are not
  // touched (they may be null). The pipeline labels the strands when it runs and styles their points when they are
  // read (Pipeline::pointSpan), so the core never holds a styled copy of the groom.
  bool labelsOnly = false;
  // The strands whose positions, t and width are written: [first, first + count) of the set (count clipped to the
  // set); the others' are left as they were, neither styled nor copied. flags and clump are written for every strand
  // as always. A pool worker copies one part of a huge tube's strands and styles only those (Pipeline::pointSpan
  // with a window); a strand's styled points do not depend on which others are styled. Ignored with explicitOnly.
  size_t first = 0;
  size_t count = SIZE_MAX;
  // Non-null: the set's memo (StyleMemo). Its parts whose keys match are used instead of computed; it is filled
  // with what this pass computed. Cleared first when its `set` is not `set` below (or `set` is 0).
  StyleMemo* keep = nullptr;
  // The caller's tag of the input set: the same non-zero tag promises the same set (the pipeline passes the
  // tube's strands generation, which moves whenever the strands are rebuilt). 0: the memo is never reused.
  uint64_t set = 0;
};

// Style `in` into `out`. `seed` and `tubeId` select the random streams; `rootWidth` and `taper` recompute the
// width where a stray's length change moves t. With style inactive, out is an exact copy of in (memcpy); an
// effect that is off (count 0, amplitude 0, strength 0, percent rounding to no strands) adds exactly nothing.
// clump id out = in.clump · max(1, clump.count) + (index of the strand's clump within its cell, 0 if off), in
// uint32 arithmetic. flags out = in.flags with kStrandStray set on exactly the chosen strays (the stage owns that
// bit). in and out must not overlap. Never throws: an inconsistent set (array sizes that disagree with
// strands × pointsPerStrand), a null output array or an allocation failure give a plain copy (missing input
// zero-filled; null arrays skipped). A set without axis data uses the per-index mean of its strands. A set without
// widths (StrandSet::width empty, as the pipeline keeps its sets: StrandParams::perPointWidth) copies none: out.width
// is the caller's (its strandWidths), and only strays that change length write theirs.
void styleStrandsInto(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                      const Ramp& taper, const StrandOutput& out);

// The same into a copy of `in` (tests, tools); an empty set if even the copy does not fit.
StrandSet styleStrands(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                       const Ramp& taper);

// The strands chosen as strays, ascending (exposed for tests): exactly round(percent/100 · S) of them, drawn
// without replacement with probability ∝ distribution(r) (Efraimidis–Spirakis keys with det::log). Strands of
// zero weight are chosen only when the weighted ones run out. Depends on the stray distribution, seed and tube
// only — never on the other effects.
std::vector<int> chooseStrays(const StrandSet& in, const StrayParams& strays, uint64_t seed, int tubeId);

// The `count` clump centres of a tube in the unit disc, (x, y) = (r cos θ, r sin θ): a sunflower with a seeded
// rotation (exposed for tests). A strand joins the centre nearest its (r, θ) (ties: the lower index).
std::vector<std::pair<double, double>> clumpCentres(int count, uint64_t seed, int tubeId);

// (cos, sin) of 2π·j/1024, j < 1024, interleaved: the frizz phases (a strand's phase is 10 bits of its draw).
const double* frizzPhaseTable() noexcept;

// The style half of a tube's expansion description (expansion.h): the frame, frizz tables, profile tables and
// clump centre curves, and per strand (out.records, sized S) the clump group and the two frizz draws. Returns
// the strays styleStrandsInto would choose with the same arguments (those strands are expanded elsewhere).
// `memo`: a memo styleStrandsInto filled for this very set (StyleMemo), or null. Its strays and clump groups are
// taken from it where their keys match `style`, `seed` and `tubeId` (checked here), else computed.
struct TubeExpansion;
struct ExpansionRecord;
std::vector<int> describeStyle(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                               TubeExpansion& out, const StyleMemo* memo = nullptr);

// describeStyle in two halves, for a description written straight into words (describeExpansionWords): the
// tables (everything but out.records, which it leaves alone; the strays returned), with `group` pointed at the
// clump groups the records take (the memo's, or `ownGroup` filled here; null without a pull), and the frizz draws
// of records[0..S) (when out.frizz).
std::vector<int> describeStyleTables(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                                     TubeExpansion& out, const StyleMemo* memo, std::vector<int>& ownGroup,
                                     const std::vector<int>*& group);
void describeFrizzDraws(uint64_t seed, int tubeId, int S, ExpansionRecord* records);

}  // namespace hairtubes
