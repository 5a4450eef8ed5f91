// What a teacher reads at each step of the education mode: the paper's figure title (Figure 2 (a)…(f), Figure 3,
// Figure 5 of "Hair Tubes", SIGGRAPH Asia 2023) and two sentences on what the step computes. Written from the paper
// (§2.1–2.4) and docs/method.md (§3–7, §12); where this app differs from the paper the caption says so, because the
// picture on screen is this app's. Colours named here are the ones educationLayers.ts draws.
import type { EducationStep } from '../link/linkSchema';

export type ShownStep = Exclude<EducationStep, 'off'>;

export interface StepCaption {
  /** The figure it reproduces, as the paper names it. */
  figure: string;
  /** The paper's caption for that panel. */
  title: string;
  /** Two sentences. */
  caption: string;
  /** A few words for the step list. */
  short: string;
}

export const STEP_CAPTIONS: Readonly<Record<ShownStep, StepCaption>> = {
  a: {
    figure: 'Figure 2 (a)',
    title: 'Smooth 1-d mesh parameterization',
    short: 'field',
    caption:
      'Each tube is coloured by its Fiedler vector, the eigenvector x₁ of the smallest non-zero eigenvalue μ of ' +
      'L x = μ M x (L the polygon Laplace–Beltrami operator of de Goes, Butts and Desbrun 2020, M the lumped mass ' +
      'matrix), rescaled to run from 0 at the root to 1 at the tip; when the level sets of x₁ are not single loops ' +
      'the next eigenvector is used, and the figures below name it. ' +
      'Education mode switches the field to the Fiedler vector as the paper does (outside it, tubes open at both ' +
      'ends get a harmonic field instead), and the stripes mark evenly spaced values of this smooth, slowly ' +
      'changing parameterization.',
  },
  b: {
    figure: 'Figure 2 (b)',
    title: 'Traced isolines',
    short: 'isolines',
    caption:
      'Level sets of the field are traced across every polygon (each split into a fan around its centre, so quads ' +
      'and n-gons behave like triangles) at the values where the tube\'s cross-sections will be. ' +
      'Near an open end or a coarse tip a level set of the Fiedler vector can be an open curve that runs off the ' +
      'boundary instead of a closed loop, and such a curve cannot be a ring.',
  },
  c: {
    figure: 'Figure 2 (c)',
    title: 'Optional cleanup of isolines',
    short: 'cleanup',
    caption:
      'Open level sets (red) are dropped and closed ones (green) are kept; between an open end\'s boundary loop, ' +
      'found with a half-edge structure, and the first closed isoline past the dropped ones, the rings are ' +
      'interpolated between those two loops (amber). ' +
      'The boundary loop itself becomes the end ring, so the tube gets closed cross-sections all the way to its ends.',
  },
  d: {
    figure: 'Figure 2 (d)',
    title: 'Finding the corresponding points in isolines',
    short: 'correspondence',
    caption:
      'Every ring is resampled to the same number of points n, wound the same way (by the sign of its vector area ' +
      'along the medial axis) and given the cyclic shift, refined to a fraction of a sample, that brings its points ' +
      'closest to the previous ring\'s (the paper uses two closest-point look-ups for this). ' +
      'The white dots mark each ring\'s point 0, the line through them is one future strand, and the small arrows ' +
      'show the winding from point 0 toward point 1.',
  },
  e: {
    figure: 'Figure 2 (e)',
    title: 'Outer hair generation',
    short: 'outer hair',
    caption:
      'Joining point j of every ring from root to tip gives outer strand j, so a tube has exactly n outer strands ' +
      'lying on its surface. ' +
      'They can be smoothed along their length and projected back onto the tube by a closest-point look-up (root ' +
      'and tip fixed), so the overall shape stays the artist\'s.',
  },
  f: {
    figure: 'Figure 2 (f)',
    title: 'Inner hair generation',
    short: 'inner hair',
    caption:
      'Each inner strand keeps one cross-section coordinate (r, θ) along its whole length and on every ring sits at ' +
      'c + r·(R(θ) − c), between the ring\'s centroid c (the medial axis) and the ring itself at parametric angle θ, ' +
      'so it interpolates the outer strands. ' +
      'A uniform scatter in the disc takes r = √u, the density ramp reshapes that distribution (Figure 5), and the ' +
      'style (clumps, frizz, strays) is applied on top.',
  },
  fig3: {
    figure: 'Figure 3',
    title: 'Fiedler vector vs geodesic distance',
    short: 'Fiedler vs geodesic',
    caption:
      'The paper first tried the geodesic distance from one end loop (computed here by the heat method from the ' +
      'root), but it ' +
      'ignores how the tube bends and gives skewed isolines; the Fiedler vector is smooth, has one minimum and one ' +
      'maximum at the two ends, and is computed for any topology without picking an end loop. ' +
      'The plot puts every vertex of one tube at (normalized geodesic distance, field value): points that only ' +
      'rise from left to right show the Fiedler vector is (nearly) a monotone function of the distance along the tube.',
  },
  fig5: {
    figure: 'Figure 5',
    title: 'Tube cross sections with varied hair distributions',
    short: 'cross-section',
    caption:
      'Each dot is one strand of a tube at its cross-section coordinate (r cos θ, r sin θ), with the n outer ' +
      'strands on the unit circle and the inner radii drawn by inverting C(r) = ∫₀ʳ ρ(s)·2s ds / C(1), so the ' +
      'density ramp ρ(r) decides how many hairs lie at each distance from the medial axis. ' +
      'The histogram counts strands per band of r against the count ρ(r)·2r / C(1) predicts; edit the ramp ' +
      '(Distribution) to pack or hollow out the tube.',
  },
  seg: {
    figure: 'Beyond the paper (§3b)',
    title: 'Branching pieces: a tree of segments',
    short: 'segments',
    caption:
      'A piece whose cross-sections split (a fork, a star of spikes, a tree) is cut, along level curves of its ' +
      'distance from the root (geodesic; for a hub of spikes, in space from its centre), into simple tubes joined ' +
      'at junctions (grey), each coloured by segment, and every segment is groomed like any tube. ' +
      'At a junction the trunk\'s last ring is divided into one cell per branch, with areas in proportion to the ' +
      'branches\' cross-sections, and each cell\'s strands continue into its branch, so every strand runs from a ' +
      'root to a tip and a junction conserves strands.',
  },
};

/** The caption of a shown step (undefined for 'off'). */
export function captionFor(step: EducationStep): StepCaption | undefined {
  return step === 'off' ? undefined : STEP_CAPTIONS[step];
}
