// Chunked text output shared by the exporters. Each text exporter is a generator of string chunks of about
// CHUNK_CHARS characters: the sync API collects them into an array (join once, or hand them to a Blob), the async
// API drains the same generator but yields to the event loop every few chunks so a page stays responsive, and the
// CLI can write each chunk to a stream as it comes (no 512 MB V8 string limit, no second copy in memory).

/** Target chunk size in UTF-16 code units; a chunk exceeds it by at most one small part (< MAX_PART_CHARS). */
export const CHUNK_CHARS = 1 << 16;
/** Upper bound of a single part pushed by the exporters (one formatted value, tuple or face line). */
export const MAX_PART_CHARS = 1 << 12;

/**
 * Collects small parts and hands them out as one joined chunk once CHUNK_CHARS is reached. Parts are joined once per
 * chunk (Array.join), never concatenated with += in a loop.
 */
export class ChunkBuilder {
  private parts: string[] = [];
  private size = 0;

  constructor(private readonly target = CHUNK_CHARS) {}

  /** Add a part; true when the pending text reached the target size (then call take()). */
  push(part: string): boolean {
    this.parts.push(part);
    this.size += part.length;
    return this.size >= this.target;
  }

  get pending(): number {
    return this.size;
  }

  /** The pending parts as one chunk, and start a new one. */
  take(): string {
    const chunk = this.parts.join('');
    this.parts = [];
    this.size = 0;
    return chunk;
  }
}

/** Progress in [0, 1], reported by a generator as it goes (monotone; the last report is exactly 1). */
export type ProgressCallback = (fraction: number) => void;

/** Turns "units done of total" into monotone onProgress calls. */
export class ProgressMeter {
  private last = -1;

  constructor(private readonly total: number, private readonly onProgress?: ProgressCallback) {}

  report(done: number): void {
    if (!this.onProgress) return;
    const fraction = this.total > 0 ? Math.min(1, Math.max(0, done / this.total)) : 1;
    if (fraction <= this.last) return;
    this.last = fraction;
    this.onProgress(fraction);
  }

  finish(): void {
    this.report(this.total);
    if (this.onProgress && this.last < 1) {
      this.last = 1;
      this.onProgress(1);
    }
  }
}

export interface AsyncChunkOptions {
  /** Yield to the event loop after this many chunks (default 16, about 1 MB of text). */
  yieldEvery?: number;
  /** Stop early: the promise rejects with the signal's reason. */
  signal?: AbortSignal;
}

/** A macrotask boundary: lets the page paint and handle input between batches of chunks. */
export function yieldToEventLoop(): Promise<void> {
  return new Promise((resolve) => setTimeout(resolve, 0));
}

/** Drain a chunk generator without freezing the page: the same chunks as Array.from(source), in order. */
export async function collectChunksAsync(source: Iterable<string>, options: AsyncChunkOptions = {}): Promise<string[]> {
  const every = Math.max(1, Math.floor(options.yieldEvery ?? 16));
  const chunks: string[] = [];
  options.signal?.throwIfAborted();
  for (const chunk of source) {
    chunks.push(chunk);
    if (chunks.length % every === 0) {
      await yieldToEventLoop();
      options.signal?.throwIfAborted();
    }
  }
  return chunks;
}
