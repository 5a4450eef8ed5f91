// Saving an export as a file: a Blob behind an object URL, clicked as a download link.
import { el } from './dom';

/**
 * How long an export's object URL lives: the browser must have read the blob by then. 10 s was enough for every
 * export up to 250 MB; bigger ones get a second more per 10 MB. (A 1 GB OBJ of 800,000 strands was still
 * cancelled by headless Chromium in four of five tries, twice with its URL alive far longer: not only the
 * lifetime, and the rest of the cause is not known.)
 */
export function downloadUrlLifetimeMs(bytes: number): number {
  return 10000 + Math.max(0, bytes) / 1e4;
}

/**
 * Before a new export, the URLs of exports at least this old are revoked at once: the blobs a page holds count
 * against one budget in Chromium, and a third export of a groom at 4000 hairs per tube (a 244 MB USD after a 210 MB
 * JSON and a 159 MB OBJ still held) was cancelled. 10 s was enough for every export up to 250 MB.
 */
export const DOWNLOAD_URL_MIN_MS = 10000;

interface LiveUrl { url: string; at: number; timer: ReturnType<typeof setTimeout> }
const live: LiveUrl[] = [];

function revoke(entry: LiveUrl): void {
  const i = live.indexOf(entry);
  if (i >= 0) live.splice(i, 1);
  clearTimeout(entry.timer);
  URL.revokeObjectURL(entry.url);
}

/** Save parts as the file `name` (the browser's download). */
export function download(name: string, parts: BlobPart[], mime: string, now: () => number = () => performance.now()): void {
  for (const entry of [...live]) if (now() - entry.at >= DOWNLOAD_URL_MIN_MS) revoke(entry);
  const blob = new Blob(parts, { type: mime });
  const url = URL.createObjectURL(blob);
  const link = el('a');
  link.href = url;
  link.download = name;
  link.click();
  const entry: LiveUrl = { url, at: now(), timer: setTimeout(() => revoke(entry), downloadUrlLifetimeMs(blob.size)) };
  live.push(entry);
}
