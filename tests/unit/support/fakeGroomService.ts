// An in-test GroomService (web/core/groomService.ts): `tubes` tubes per mesh, tube ids in `crash` crash, in `bad`
// fail; each groom resolves 50 ms later (streaming its tubes first), and a newer groom, a cancel or a load
// supersedes the running one, as the pool does. A mesh whose bytes read 'bad' does not parse.
import type { GroomHandlers, GroomOptions, GroomResult, GroomService, LoadResult, MeshSource, TubeResult } from '../../../web/core/groomService';
import type { GroomParams, GroomParamsPatch, GroomStats, StrandBuffers, TubeStats, ValidationReport } from '../../../web/core/session';
import { AppState } from '../../../web/app/state/state';
import { concatBuffers } from '../../../web/core/strandBuffers';

export function strand(tube: number, points = 3): StrandBuffers {
  const positions = new Float32Array(points * 3).map((_, i) => tube + i * 0.1);
  const t = new Float32Array(points).map((_, i) => i / (points - 1));
  return {
    positions, offsets: new Uint32Array([0, points]), tube: new Uint32Array([tube]), r: new Float32Array(1),
    theta: new Float32Array(1), flags: new Uint32Array(1), rootUV: new Float32Array(2), color: new Float32Array(3), clump: new Uint32Array(1),
    t, width: new Float32Array(points).fill(0.01),
  };
}

export function tubeStats(id: number, status = 'ok', message?: string): TubeStats {
  return {
    id, status, message, class: 'open-both', vertices: 10, faces: 8, eigenvalues: [], field: 'harmonic',
    chosenEigenvector: -1, flipped: false, rings: 3, strands: status === 'ok' ? 1 : 0, points: status === 'ok' ? 3 : 0,
    warnings: [], strays: 0, subTubes: 0, ms: { operators: 1, field: 2, rings: 3, strands: 4, style: 0 }, diagnostics: null,
  };
}

/** A fake pool: `tubes` tubes, tube ids in `crash` crash, `bad` fail; resolves on a microtask chain. */
export class FakeService implements GroomService {
  readonly workerCount = 1;
  grooms: GroomParamsPatch[] = [];
  loads = 0;
  crash = new Set<number>();
  bad = new Set<number>();
  private job = 0;
  private current: { jobId: number; resolve: (r: GroomResult) => void; partial: GroomResult } | null = null;
  constructor(public tubes = 2) {}

  async load(source: MeshSource): Promise<LoadResult> {
    // A dropped OBJ/PLY comes as a Blob (the page never reads it; the real workers do).
    const text = source.kind === 'file' ? new TextDecoder().decode(source.bytes) : source.kind === 'blob' ? await source.blob.text() : '';
    if (text === 'bad') throw new Error('parse-error: line 1');
    this.loads++;
    // One boundary loop each: the load-time report cannot tell a card from a closed tip ('unknown').
    const tubes = Array.from({ length: this.tubes }, (_, id) => ({
      id, vertices: 10, faces: 8, faceSizes: { 4: 8 }, boundaryLoops: [5], nonManifoldEdges: 0, nonManifoldVertices: 0,
      euler: 1, genus: 0, nonFinite: false, warnings: [], class: 'unknown' as const,
    }));
    const report: ValidationReport = { clean: {} as ValidationReport['clean'], tubes };
    return {
      name: source.name, tubeCount: this.tubes, report,
      mesh: { meshPositions: new Float32Array(9), meshTriangles: new Uint32Array([0, 1, 2]), meshEdges: new Uint32Array(0), vertexTube: new Uint32Array(3) },
    };
  }

  /** Each recycle() call's tubes; their arrays are detached, as a transfer to a worker leaves them. */
  recycled: Array<readonly TubeResult[]> = [];
  /** Each recycle() call's merged buffers (undefined: not handed back). */
  recycledMerged: Array<StrandBuffers | undefined> = [];
  recycle(tubes: readonly TubeResult[], merged?: StrandBuffers): void {
    this.recycled.push(tubes);
    this.recycledMerged.push(merged);
    for (const t of tubes) {
      const buffers = Object.values(t.buffers ?? {}).map((a) => (a as Float32Array).buffer as ArrayBuffer);
      structuredClone(buffers, { transfer: [...new Set(buffers)] });
    }
  }

  /** How long a groom's exact result takes. */
  exactMs = 50;
  /** Per groom, whether it asked for a preview (GroomOptions.preview), and for the preview only (previewOnly). */
  previews: boolean[] = [];
  previewOnly: boolean[] = [];

  groom(params: GroomParamsPatch, handlers?: GroomHandlers, options: GroomOptions = {}): { jobId: number; done: Promise<GroomResult> } {
    this.grooms.push(params);
    this.previews.push(options.preview === true);
    this.previewOnly.push(options.preview === true && options.previewOnly === true);
    const jobId = ++this.job;
    if (this.current) this.current.resolve({ ...this.current.partial, cancelled: true });
    const tubes: TubeResult[] = [];
    const crashes: GroomResult['crashes'] = [];
    for (let id = 0; id < this.tubes; id++) {
      if (this.crash.has(id)) { crashes.push({ tube: id, message: 'RuntimeError: unreachable' }); tubes.push({ tube: id, stats: tubeStats(id, 'internal', 'worker crashed') }); continue; }
      if (this.bad.has(id)) { tubes.push({ tube: id, stats: tubeStats(id, 'no-valid-field', 'no field passes') }); continue; }
      tubes.push({ tube: id, stats: tubeStats(id), buffers: strand(id + jobId * 100) });
    }
    const buffers = concatBuffers(tubes.flatMap((t) => (t.buffers ? [t.buffers] : [])));
    const stats: GroomStats = {
      tubes: tubes.map((t) => t.stats),
      totals: { tubes: this.tubes, groomed: tubes.filter((t) => t.buffers).length, failed: tubes.filter((t) => !t.buffers).length,
        strands: buffers.offsets.length - 1, points: buffers.positions.length / 3,
        ms: { load: 0, operators: 0, field: 0, rings: 0, strands: 0, style: 0, segments: 0, buffers: 0.5, run: 1 } },
      checksum: `fnv1a32:${jobId.toString(16).padStart(8, '0')}`,
      counters: { loads: 1, operators: 0, eigenSolves: 0, fields: 0, rings: 0, strands: 0, styles: 0, buffers: 0 },
    };
    const result: GroomResult = { jobId, cancelled: false, tubes, stats, buffers, crashes };
    // A preview: every tube's (empty) words 10 ms in, before the exact result; previewOnly: then the job ends,
    // cancelled, with no tubes (as the pool's).
    if (options.preview) {
      setTimeout(() => {
        if (this.current?.jobId !== jobId) return;
        handlers?.onPreview?.({ jobId, tubes: tubes.map(() => new Uint32Array(0)), transferBytes: 0, ms: 10 });
        if (options.previewOnly && this.current?.jobId === jobId) {
          this.current.resolve({ ...result, cancelled: true, tubes: [] });
          this.current = null;
        }
      }, 10);
    }
    const done = new Promise<GroomResult>((resolve) => {
      this.current = { jobId, resolve, partial: result };
      setTimeout(() => {
        for (const t of tubes) handlers?.onTube?.(t, jobId);
        if (this.current?.jobId === jobId) this.current = null;
        resolve(result);
      }, this.exactMs);
    });
    return { jobId, done };
  }

  cancel(): void {
    if (this.current) { this.current.resolve({ ...this.current.partial, cancelled: true }); this.current = null; }
  }

  params(): GroomParams { return new AppState().params; }
  dispose(): void {}
}

