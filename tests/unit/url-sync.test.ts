// Keeping the URL in step with the groom: debounced replaceState, pushState only when the mesh changes,
// autosave, restore order and share links — against a fake window (no DOM).
import { describe, expect, it } from 'vitest';
import { encodeGroom } from './support/v1Link';
import { decodeFragment, encodeFragment } from '../../web/app/link/linkCodec';
import { defaultLinkState, type LinkState } from '../../web/app/link/linkSchema';
import {
  AUTOSAVE_KEY, LEGACY_AUTOSAVE_KEY, restoreState, shareLink, UrlSync, withStateFragment, type StorageLike, type UrlEnv,
} from '../../web/app/link/urlSync';

type Event = 'popstate' | 'hashchange' | 'pagehide';

/** A fake window: manual clock, a history that records calls and moves location, a Map storage. */
function fakeEnv(initialHash = '') {
  let now = 0;
  let nextId = 1;
  const timers = new Map<number, { at: number; fn: () => void }>();
  const entries = [`https://hairtubes.example/app/?q=1${initialHash}`];
  let index = 0;
  const calls: Array<{ kind: 'replace' | 'push'; url: string }> = [];
  const listeners = new Map<Event, Set<() => void>>();
  const store = new Map<string, string>();
  const hashOf = (href: string) => { const i = href.indexOf('#'); return i < 0 ? '' : href.slice(i); };
  const resolve = (url: string) => entries[index].split('#')[0] + url;
  const storage: StorageLike = { getItem: (k) => store.get(k) ?? null, setItem: (k, val) => { store.set(k, val); } };
  const env: UrlEnv = {
    location: { get href() { return entries[index]; }, get hash() { return hashOf(entries[index]); } },
    history: {
      replaceState: (_d, _u, url) => { calls.push({ kind: 'replace', url: String(url) }); entries[index] = resolve(String(url)); },
      pushState: (_d, _u, url) => { calls.push({ kind: 'push', url: String(url) }); entries.splice(index + 1, Infinity, resolve(String(url))); index++; },
    },
    setTimeout: (fn, ms) => { const id = nextId++; timers.set(id, { at: now + ms, fn }); return id; },
    clearTimeout: (id) => { timers.delete(id as number); },
    addEventListener: (type, fn) => { if (!listeners.has(type)) listeners.set(type, new Set()); listeners.get(type)!.add(fn); },
    removeEventListener: (type, fn) => { listeners.get(type)?.delete(fn); },
    storage,
  };
  return {
    env, calls, store, storage,
    get entries() { return entries; },
    advance(ms: number) {
      now += ms;
      for (const [id, t] of [...timers].sort((a, b) => a[1].at - b[1].at)) {
        if (t.at <= now) { timers.delete(id); t.fn(); }
      }
    },
    pendingTimers: () => timers.size,
    fire(type: Event) { for (const fn of listeners.get(type) ?? []) fn(); },
    listenerCount: () => [...listeners.values()].reduce((n, s) => n + s.size, 0),
    /** Back: move in history and fire what a browser fires for a fragment entry. */
    back() { index--; this.fire('popstate'); this.fire('hashchange'); },
    /** The user edits the fragment in the address bar. */
    navigate(hash: string) { entries.splice(index + 1, Infinity, entries[index].split('#')[0] + hash); index++; this.fire('popstate'); this.fire('hashchange'); },
  };
}

function withHairs(n: number, base: LinkState = defaultLinkState()): LinkState {
  return { ...base, params: { ...base.params, hairsPerTube: n } };
}

const sample = (id: string): LinkState => ({ ...defaultLinkState(), source: { kind: 'sample', id } });

describe('url sync: history', () => {
  it('coalesces a burst of edits (a slider drag) into one replaceState with the last state', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    for (let i = 1; i <= 60; i++) { sync.update(withHairs(i)); w.advance(16); }  // ~1 s of drag at 60 Hz
    expect(w.calls).toEqual([]);
    w.advance(300);
    expect(w.calls).toHaveLength(1);
    expect(w.calls[0].kind).toBe('replace');
    const back = decodeFragment(w.env.location.hash);
    expect(back.ok && back.state.params.hairsPerTube).toBe(60);
    expect(w.entries).toHaveLength(1);
    expect(w.env.location.href.startsWith('https://hairtubes.example/app/?q=1#s=2.')).toBe(true);
  });

  it('writes once per pause, and not at all when nothing changed', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    sync.update(withHairs(5)); w.advance(400);
    sync.update(withHairs(5)); w.advance(400);   // same state: the URL already says so
    sync.update(withHairs(6)); w.advance(400);
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'replace']);
  });

  it('pushes one entry when the mesh changes, after writing the old mesh\'s pending edit', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    sync.update(sample('braid')); w.advance(400);
    sync.update(withHairs(77, sample('braid')));  // pending…
    sync.update(sample('one_lock'));               // …flushed into the braid entry, then a new entry
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'replace', 'push']);
    const old = decodeFragment(w.entries[0].slice(w.entries[0].indexOf('#')));
    expect(old.ok && old.state.params.hairsPerTube).toBe(77);
    for (let i = 0; i < 30; i++) { sync.update(withHairs(i, sample('one_lock'))); w.advance(50); }
    w.advance(400);
    expect(w.calls.filter((c) => c.kind === 'push')).toHaveLength(1);
    expect(w.entries).toHaveLength(2);
  });

  it('the first write of a fresh page replaces (no entry to go back to)', () => {
    const w = fakeEnv();
    new UrlSync(w.env).update(sample('one_lock'));
    w.advance(400);
    expect(w.calls.map((c) => c.kind)).toEqual(['replace']);
  });

  it('opened from a link, an edit of the same mesh replaces that entry; another mesh pushes', () => {
    const w = fakeEnv(encodeFragment(sample('braid')));
    const sync = new UrlSync(w.env);
    sync.update(withHairs(9, sample('braid'))); w.advance(400);
    sync.update(sample('open_tube'));
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'push']);
  });

  it('never pushes with pushOnSourceChange: false', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env, { pushOnSourceChange: false });
    for (const id of ['a', 'b', 'c', 'd']) { sync.update(sample(id)); w.advance(400); }
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'replace', 'replace', 'replace']);
  });

  it('keeps other fragment parts and replaces a legacy #g= part', () => {
    expect(withStateFragment('#debug=1&g=abc&x', '#s=2.j.e30')).toBe('#s=2.j.e30&debug=1&x');
    expect(withStateFragment('', '#s=2.j.e30')).toBe('#s=2.j.e30');
    const w = fakeEnv(`#g=${encodeGroom({ v: 1, params: {}, sample: 'braid' })}&debug`);
    const sync = new UrlSync(w.env);
    sync.update(withHairs(3, sample('braid'))); w.advance(400);
    expect(w.calls.map((c) => c.kind)).toEqual(['replace']);  // the v1 link's mesh is the same mesh
    expect(w.env.location.hash).toMatch(/^#s=2\.z\.[A-Za-z0-9_-]+&debug$/);
  });

  it('flushes on pagehide and before a share; dispose drops the rest', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    sync.update(withHairs(11));
    w.fire('pagehide');
    expect(w.calls).toHaveLength(1);
    sync.update(withHairs(12));
    const url = sync.shareLink(withHairs(12));
    expect(w.calls).toHaveLength(2);
    expect(url).toBe(w.env.location.href);
    sync.update(withHairs(13));
    sync.dispose();
    w.advance(1000);
    expect(w.calls).toHaveLength(2);
    expect(w.listenerCount()).toBe(0);
  });

  it('refuses to write a state over the fragment limit', () => {
    const w = fakeEnv();
    const tooLong: number[] = [];
    const sync = new UrlSync(w.env, { onTooLong: (n) => tooLong.push(n) });
    let x = 12345;
    const flip = Array.from({ length: 65536 }, () => (x = (x * 1103515245 + 12345) % 2 ** 30));
    sync.update({ ...defaultLinkState(), params: { ...defaultLinkState().params, flip } });
    w.advance(400);
    expect(w.calls).toEqual([]);
    expect(tooLong).toHaveLength(1);
    expect(tooLong[0]).toBeGreaterThan(64 * 1024);
  });
});

describe('url sync: navigation', () => {
  it('Back restores the previous mesh once (popstate + hashchange), dropping a pending write', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    const seen: unknown[] = [];
    sync.onNavigate((r) => seen.push(r.ok ? r.state.source : r.reason));
    sync.update(sample('braid')); w.advance(400);
    sync.update(sample('one_lock'));
    sync.update(withHairs(5, sample('one_lock')));  // pending for the one_lock entry
    w.back();
    expect(seen).toEqual([{ kind: 'sample', id: 'braid' }]);
    w.advance(1000);
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'push']);  // the pending edit did not overwrite braid
    sync.update(withHairs(8, sample('braid'))); w.advance(400);        // the restored mesh: replace, no push
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'push', 'replace']);
  });

  it('reports an edited fragment: absent, damaged or a state; the next write replaces', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    const seen: string[] = [];
    const off = sync.onNavigate((r) => seen.push(r.ok ? `ok ${r.state.source.kind === 'sample' ? r.state.source.id : ''}` : r.reason));
    sync.update(sample('braid')); w.advance(400);
    w.navigate('#notes');
    w.navigate('#s=2.z.!!');
    w.navigate(encodeFragment(sample('one_lock')));
    expect(seen).toEqual(['absent', 'damaged', 'ok one_lock']);
    sync.update(withHairs(4, sample('one_lock'))); w.advance(400);
    expect(w.calls.map((c) => c.kind)).toEqual(['replace', 'replace']);
    off();
    w.back();
    expect(seen).toHaveLength(3);
  });
});

describe('url sync: autosave and restore', () => {
  it('mirrors every write to storage, and restores from it without a link', () => {
    const w = fakeEnv();
    const sync = new UrlSync(w.env);
    sync.update(withHairs(42, sample('braid'))); w.advance(400);
    expect(w.store.get(AUTOSAVE_KEY)).toBe(w.env.location.hash.slice(1));
    const restored = restoreState('', w.storage);
    expect(restored).toMatchObject({ from: 'autosave', state: { source: { id: 'braid' }, params: { hairsPerTube: 42 } }, warnings: [] });
  });

  it('a link wins over the autosave; a damaged link is named and the autosave used', () => {
    const w = fakeEnv();
    w.store.set(AUTOSAVE_KEY, encodeFragment(sample('braid')).slice(1));
    expect(restoreState(encodeFragment(sample('one_lock')), w.storage)).toMatchObject({ from: 'link', state: { source: { id: 'one_lock' } } });
    const damaged = restoreState('#s=2.z.AAAA', w.storage);
    expect(damaged).toMatchObject({ from: 'autosave', state: { source: { id: 'braid' } }, linkError: expect.stringMatching(/^this link is damaged/) });
    const newer = restoreState('#s=9.z.AAAA', null);
    expect(newer).toEqual({ from: 'none', linkError: expect.stringMatching(/newer hairtubes \(schema 9\)/) });
    expect(restoreState('', null)).toEqual({ from: 'none' });
  });

  it('reads the v1 autosave key', () => {
    const w = fakeEnv();
    w.store.set(LEGACY_AUTOSAVE_KEY, encodeGroom({ v: 1, params: { jitter: 0.75 }, sample: 'braid' }));
    expect(restoreState('', w.storage)).toMatchObject({ from: 'autosave', state: { source: { id: 'braid' }, params: { jitter: 0.75 } } });
  });

  it('survives a storage that throws', () => {
    const w = fakeEnv();
    const broken: StorageLike = { getItem: () => { throw new Error('denied'); }, setItem: () => { throw new Error('quota'); } };
    const sync = new UrlSync({ ...w.env, storage: broken });
    sync.update(withHairs(2)); w.advance(400);
    expect(w.calls).toHaveLength(1);
    expect(restoreState('', broken)).toEqual({ from: 'none' });
  });
});

describe('share links', () => {
  it('is the page URL with the state as its fragment, replacing any old one', () => {
    const state = withHairs(321, sample('braid'));
    const url = shareLink(state, 'https://hairtubes.example/app/?q=1#g=old&x');
    expect(url.startsWith('https://hairtubes.example/app/?q=1#s=2.')).toBe(true);
    expect(decodeFragment(new URL(url).hash)).toMatchObject({ ok: true, state });
    expect(shareLink(state, 'http://localhost:5173/')).toBe(`http://localhost:5173/${encodeFragment(state)}`);
  });
});
