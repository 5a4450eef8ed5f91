// A scripted stand-in for CoreSession, shared by the handler and pool tests: the protocol logic does not need the
// core. The "mesh" is the text `tubes N`; a run makes hairsPerTube strands of 4 points per active tube, with
// positions that depend on the tube and the hair count (so a restyle changes the checksum).
import { HairtubesError } from '../../../web/core/errors';
import type { SessionLike } from '../../../web/core/handler';
import type { GroomParamsPatch, RunResult } from '../../../web/core/session';
import { boxOf, type PositionsBox } from '../../../web/core/positionsBox';

/** A scripted mesh of N tubes; `vertices` (one per tube) go into its report, for the pool's cost split. */
export const scriptedMeshBytes = (tubes: number, vertices?: readonly number[]) =>
  new TextEncoder().encode(`tubes ${tubes}${vertices ? ` vertices ${vertices.join(',')}` : ''}`);

export class ScriptedSession implements SessionLike {
  params_: Record<string, unknown> = { hairsPerTube: 3, seed: 1 };
  active: number[] = [];
  tubes = 0;
  runs = 0;
  /** The last run's positions, for positionsBox (the core's box of them). */
  private positions = new Float32Array(0);
  /** Throw a non-HairtubesError (as a wasm abort does) when this tube runs. */
  abortOn = -1;

  constructor(private readonly hooks: { onRun?: (tube: number) => void } = {}) {}

  vertices: number[] = [];

  loadMesh(bytes: Uint8Array): void {
    const m = /^tubes (\d+)(?: vertices ([\d,]+))?$/.exec(new TextDecoder().decode(bytes).trim());
    if (!m) throw new HairtubesError('parse-error', 'not a scripted mesh');
    this.tubes = Number(m[1]);
    this.vertices = m[2] ? m[2].split(',').map(Number) : [];
  }
  debugAbortOnTube(tube: number): void {
    this.abortOn = tube;
  }
  loadIndexed(): void {
    throw new HairtubesError('invalid-argument', 'unsupported');
  }
  setParams(patch: GroomParamsPatch | Record<string, unknown>): void {
    const h = (patch as { hairsPerTube?: unknown }).hairsPerTube;
    if (h !== undefined && (typeof h !== 'number' || h < 1)) throw new HairtubesError('invalid-argument', 'hairsPerTube: out of range');
    this.params_ = { ...this.params_, ...patch };
  }
  params() {
    return this.params_ as never;
  }
  setActiveTubes(ids: readonly number[]): void {
    this.active = [...ids];
  }
  tubeCount(): number {
    return this.tubes;
  }
  report() {
    return { clean: {} as never, tubes: this.vertices.map((vertices, id) => ({ id, vertices }) as never) };
  }
  counters() {
    return { loads: 1, operators: 0, eigenSolves: 0, fields: 0, rings: 0, strands: this.runs, styles: 0, buffers: 0 };
  }
  positionsBox(): PositionsBox {
    return boxOf(this.positions);
  }
  run(): RunResult {
    if (this.tubes === 0) throw new HairtubesError('empty-mesh', 'no mesh loaded');
    const ids = this.active.length ? this.active.filter((t) => t < this.tubes) : [...Array(this.tubes).keys()];
    for (const id of ids) this.hooks.onRun?.(id);
    if (ids.includes(this.abortOn)) throw new Error('RuntimeError: unreachable');
    this.runs++;
    const hairs = this.params_.hairsPerTube as number;
    const S = ids.length * hairs;
    const positions = new Float32Array(S * 12).map((_, i) => ids[Math.floor(i / (hairs * 12))] * 10 + i * 0.001 + hairs);
    this.positions = positions;
    const f = (n: number) => new Float32Array(n);
    const u = (n: number) => new Uint32Array(n);
    return {
      stats: {
        tubes: ids.map((id) => ({
          id, status: 'ok', class: 'open-both', vertices: 10, faces: 8, eigenvalues: [], field: 'harmonic',
          chosenEigenvector: -1, flipped: false, rings: 4, strands: hairs, points: hairs * 4, warnings: [],
          strays: 0, subTubes: 0, ms: { operators: 0, field: 0, rings: 0, strands: 0, style: 0 }, diagnostics: null,
        })),
        totals: {} as never,
        checksum: '',
        counters: this.counters(),
      },
      buffers: {
        positions, offsets: Uint32Array.from({ length: S + 1 }, (_, i) => i * 4),
        tube: Uint32Array.from({ length: S }, (_, i) => ids[Math.floor(i / hairs)]),
        r: f(S), theta: f(S), flags: u(S), rootUV: f(2 * S), color: f(3 * S), clump: u(S), t: f(S * 4), width: f(S * 4),
      },
      debug: {
        meshPositions: f(30), meshTriangles: u(24), meshEdges: u(16), vertexTube: u(10), field: f(10),
        isolinePoints: f(0), isolineOffsets: u(1), ringPoints: f(0), ringOffsets: u(1), medialPoints: f(0), medialOffsets: u(1),
        isolineFlags: u(0), ringFlags: u(0), geodesic: f(0),
        cellPoints: f(0), cellOffsets: u(1), cellTube: u(0), subTubeRingPoints: f(0), subTubeRingOffsets: u(1), subTubeInfo: u(0),
        segment: f(10).fill(NaN),
      },
    };
  }
}
