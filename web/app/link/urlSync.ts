// Keeps the URL fragment (and the autosave) in step with the groom, and builds share links.
//
// History policy: every edit (params, display, camera, education step) *replaces* the current history entry,
// debounced (300 ms: a slider drag writes once, after it settles), so Back never walks through slider
// positions. Only a change of mesh (state.source) *pushes* an entry (pushOnSourceChange, default on): Back
// then returns to the previous mesh with its last settings — the app must restore on onNavigate for that.
// A write also mirrors the fragment to localStorage (a reload without a link resumes the groom).
// DOM-free: the window, history, timers and storage are injected (browserUrlEnv() gives the real ones).
import { decodeFragment, encodeFragment, MAX_FRAGMENT_CHARS, type DecodeResult } from './linkCodec';
import type { LinkState, ValidateOptions } from './linkSchema';

export const AUTOSAVE_KEY = 'hairtubes.state.v2';
/** The v1 autosave (web/app/link.ts): base64url JSON without "g=". Read once, never written. */
export const LEGACY_AUTOSAVE_KEY = 'hairtubes.groom.v1';
export const DEFAULT_DELAY_MS = 300;

export interface HistoryLike {
  replaceState(data: unknown, unused: string, url?: string | URL | null): void;
  pushState(data: unknown, unused: string, url?: string | URL | null): void;
}

export interface StorageLike {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
}

export interface UrlEnv {
  readonly location: { readonly href: string; readonly hash: string };
  readonly history: HistoryLike;
  setTimeout(fn: () => void, ms: number): unknown;
  clearTimeout(handle: unknown): void;
  addEventListener?(type: 'popstate' | 'hashchange' | 'pagehide', fn: () => void): void;
  removeEventListener?(type: 'popstate' | 'hashchange' | 'pagehide', fn: () => void): void;
  /** null: no autosave (private mode, tests). */
  readonly storage?: StorageLike | null;
}

export function browserUrlEnv(win: Window = window): UrlEnv {
  let storage: StorageLike | null = null;
  try {
    storage = win.localStorage;  // throws in some sandboxed frames
  } catch {
    storage = null;
  }
  return {
    location: win.location,
    history: win.history,
    setTimeout: (fn, ms) => win.setTimeout(fn, ms),
    clearTimeout: (handle) => win.clearTimeout(handle as number),
    addEventListener: (type, fn) => win.addEventListener(type, fn),
    removeEventListener: (type, fn) => win.removeEventListener(type, fn),
    storage,
  };
}

/** `hash` with its hairtubes part (s= or legacy g=) replaced by `fragment` ("#s=…"); other "&" parts kept. */
export function withStateFragment(hash: string, fragment: string): string {
  const others = (hash.startsWith('#') ? hash.slice(1) : hash)
    .split('&')
    .filter((part) => part !== '' && !part.startsWith('s=') && !part.startsWith('g='));
  return [fragment, ...others].join('&');
}

/** The full URL that reproduces `state`: the page's URL (`href`) with the state as its fragment. */
export function shareLink(state: LinkState, href: string): string {
  const hashAt = href.indexOf('#');
  return (hashAt < 0 ? href : href.slice(0, hashAt)) + encodeFragment(state);
}

export type Restored =
  | { from: 'link' | 'autosave'; state: LinkState; warnings: string[]; linkError?: string }
  | { from: 'none'; linkError?: string };

/**
 * The state to start with: the link's, else the autosave's (v2, then the v1 key), else none. `linkError` is the
 * message for a link that was there but could not be read (damaged, newer): show it, then go on.
 */
export function restoreState(hash: string, storage: StorageLike | null | undefined, options: ValidateOptions = {}): Restored {
  let linkError: string | undefined;
  const link = decodeFragment(hash, options);
  if (link.ok) return { from: 'link', state: link.state, warnings: link.warnings };
  if (link.reason !== 'absent') linkError = link.message;
  const saved = readAutosave(storage, options);
  if (saved) return { from: 'autosave', state: saved.state, warnings: saved.warnings, linkError };
  return { from: 'none', linkError };
}

function readAutosave(storage: StorageLike | null | undefined, options: ValidateOptions): Extract<DecodeResult, { ok: true }> | null {
  if (!storage) return null;
  for (const [key, prefix] of [[AUTOSAVE_KEY, '#'], [LEGACY_AUTOSAVE_KEY, '#g=']] as const) {
    let text: string | null = null;
    try {
      text = storage.getItem(key);
    } catch {
      text = null;
    }
    if (!text) continue;
    const result = decodeFragment(prefix + text, options);
    if (result.ok) return result;
  }
  return null;
}

export interface UrlSyncOptions {
  delayMs?: number;
  /** Push a history entry when the mesh changes (see the header); false: replace only, ever. */
  pushOnSourceChange?: boolean;
  /** Called instead of writing when a state's fragment is over the decoder's limit. */
  onTooLong?: (chars: number) => void;
  /** For decoding on navigation (the sample ids the app knows). */
  validate?: ValidateOptions;
}

const sourceKey = (state: LinkState): string => JSON.stringify(state.source);

export class UrlSync {
  private readonly delayMs: number;
  private readonly pushOnSourceChange: boolean;
  private timer: unknown = null;
  private pending: LinkState | null = null;
  /** The source of the state in the current history entry (null: none of ours yet). */
  private entrySource: string | null = null;
  /** The hash last handled by onNavigate (popstate and hashchange both fire for one Back). */
  private navigatedHash: string | null = null;
  private readonly cleanups: Array<() => void> = [];

  constructor(private readonly env: UrlEnv, private readonly options: UrlSyncOptions = {}) {
    this.delayMs = options.delayMs ?? DEFAULT_DELAY_MS;
    this.pushOnSourceChange = options.pushOnSourceChange ?? true;
    // Opened from a link: that entry already shows its mesh, so the first edit replaces it.
    const current = decodeFragment(env.location.hash, options.validate);
    if (current.ok) this.entrySource = sourceKey(current.state);
    this.listen('pagehide', () => this.flush());
  }

  /** The state changed: write it soon (coalesced), or at once as a new entry when the mesh changed. */
  update(state: LinkState): void {
    const previous = this.pending ? sourceKey(this.pending) : this.entrySource;
    if (this.pushOnSourceChange && previous !== null && sourceKey(state) !== previous) {
      this.flush();  // the old mesh's last settings stay in its entry
      this.write(state, 'push');
      return;
    }
    this.pending = state;
    if (this.timer !== null) this.env.clearTimeout(this.timer);
    this.timer = this.env.setTimeout(() => { this.timer = null; this.flush(); }, this.delayMs);
  }

  /** Write a pending state now (before a share, on pagehide). */
  flush(): void {
    if (this.timer !== null) { this.env.clearTimeout(this.timer); this.timer = null; }
    const state = this.pending;
    this.pending = null;
    if (state) this.write(state, 'replace');
  }

  get hasPending(): boolean {
    return this.pending !== null;
  }

  /** The share link for `state` (pending writes flushed first, so the address bar agrees). */
  shareLink(state: LinkState): string {
    this.flush();
    return shareLink(state, this.env.location.href);
  }

  /**
   * Back/Forward or an edited fragment: `onState` gets the decoded state to restore (or the reason it could not
   * be read; 'absent' when the entry has no state). A pending write is dropped: it belongs to the entry left.
   */
  onNavigate(onState: (result: DecodeResult) => void): () => void {
    const handle = (): void => {
      const hash = this.env.location.hash;
      if (hash === this.navigatedHash) return;
      this.navigatedHash = hash;
      if (this.timer !== null) { this.env.clearTimeout(this.timer); this.timer = null; }
      this.pending = null;
      const result = decodeFragment(hash, this.options.validate);
      this.entrySource = result.ok ? sourceKey(result.state) : null;
      onState(result);
    };
    const offPop = this.listen('popstate', handle);
    const offHash = this.listen('hashchange', handle);
    return () => { offPop(); offHash(); };
  }

  dispose(): void {
    if (this.timer !== null) { this.env.clearTimeout(this.timer); this.timer = null; }
    this.pending = null;
    for (const cleanup of this.cleanups.splice(0)) cleanup();
  }

  private write(state: LinkState, mode: 'replace' | 'push'): void {
    const fragment = encodeFragment(state);
    if (fragment.length > MAX_FRAGMENT_CHARS) { this.options.onTooLong?.(fragment.length); return; }
    this.entrySource = sourceKey(state);
    this.navigatedHash = null;
    const hash = withStateFragment(this.env.location.hash, fragment);
    try {
      if (mode === 'push') this.env.history.pushState(null, '', hash);
      else if (this.env.location.hash !== hash) this.env.history.replaceState(null, '', hash);
    } catch {
      // Some embedders refuse history writes (or rate-limit them); the groom goes on, the address bar lags.
    }
    try {
      this.env.storage?.setItem(AUTOSAVE_KEY, fragment.slice(1));
    } catch {
      // Private mode or quota: the groom still works, it just is not remembered.
    }
  }

  private listen(type: 'popstate' | 'hashchange' | 'pagehide', fn: () => void): () => void {
    if (!this.env.addEventListener) return () => {};
    this.env.addEventListener(type, fn);
    const off = (): void => this.env.removeEventListener?.(type, fn);
    this.cleanups.push(off);
    return off;
  }
}
