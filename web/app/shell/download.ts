// Saving an export as a file: a Blob behind an object URL, clicked as a download link.
import { el } from './dom';

/**
 * How long an export's object URL lives: the browser must have read the blob by then. Revoked 10 s after the
 * click, a 1 GB OBJ export (800,000 strands) was cancelled in Chromium while its download was still reading it, so
 * a minute plus a second per 10 MB. Not revoked when the next export starts: that may be while this one is read.
 */
export function downloadUrlLifetimeMs(bytes: number): number {
  return 60000 + Math.max(0, bytes) / 1e4;
}

/** Save parts as the file `name` (the browser's download). */
export function download(name: string, parts: BlobPart[], mime: string): void {
  const blob = new Blob(parts, { type: mime });
  const url = URL.createObjectURL(blob);
  const link = el('a');
  link.href = url;
  link.download = name;
  link.click();
  window.setTimeout(() => URL.revokeObjectURL(url), downloadUrlLifetimeMs(blob.size));
}
