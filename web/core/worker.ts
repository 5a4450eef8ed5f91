// The module worker of the pool (pool.ts): one core, one long-lived CoreSession, all logic in handler.ts.
// Messages that arrive while the core is still loading wait for it, in order. A failed start or a wasm abort is
// reported as a fatal error; the pool then terminates this worker and starts a fresh one. The worker holds a Web
// Lock named after itself for its whole life (protocol.ts, AliveMessage), so the pool learns at once when its thread
// ends without a word.
import { CoreSession } from './session';
import { Handler, toWireError } from './handler';
import { loadCoreBrowser } from './loadCoreBrowser';
import type { MainToWorker, Post, WorkerToMain } from './protocol';

interface WorkerScope {
  readonly name?: string;
  postMessage(message: WorkerToMain, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<MainToWorker>) => void): void;
  addEventListener(type: 'unhandledrejection', listener: (event: PromiseRejectionEvent) => void): void;
}
const scope = self as unknown as WorkerScope;
const post: Post = (message, transfer = []) => scope.postMessage(message, transfer);

const lockName = typeof scope.name === 'string' ? scope.name : '';
const locks = (navigator as { locks?: LockManager }).locks;
if (lockName && locks) {
  // Never released: the lock goes when the thread does.
  locks.request(lockName, () => {
    post({ type: 'alive', lock: lockName });
    return new Promise<never>(() => {});
  }).catch(() => {});
}

const handler: Promise<Handler | null> = loadCoreBrowser().then(
  (core) => {
    const h = new Handler(new CoreSession(core), post);
    h.ready(core.version());
    return h;
  },
  (error: unknown) => {
    post({ type: 'error', id: -1, error: toWireError(error), fatal: true });
    return null;
  },
);

/** A load of a Blob (a dropped file) with the blob read into bytes here, off the main thread. */
async function readBlob(message: MainToWorker): Promise<MainToWorker> {
  if (message.type !== 'load' || message.source.kind !== 'blob') return message;
  const { name, format, blob } = message.source;
  return { ...message, source: { kind: 'file', name, format, bytes: new Uint8Array(await blob.arrayBuffer()) } };
}

// Chained so messages are handled in arrival order even while the core loads or a dropped file is read; a groom's
// loop yields between tubes (its promise is not awaited), so the next message's handling starts while the stale
// job is parked (and stops it).
let chain: Promise<Handler | null> = handler;
scope.addEventListener('message', (event) => {
  chain = chain.then(async (h) => {
    if (!h) return h;
    let message: MainToWorker;
    try {
      message = await readBlob(event.data);
    } catch (error) {
      const id = event.data.type === 'load' ? event.data.id : -1;
      post({ type: 'error', id, error: { code: 'invalid-argument', message: `could not read the file: ${error instanceof Error ? error.message : String(error)}`, tube: -1 } });
      return h;
    }
    void h.handle(message);
    return h;
  });
});

scope.addEventListener('unhandledrejection', (event) => {
  post({ type: 'error', id: -1, error: toWireError(event.reason), fatal: true });
});
