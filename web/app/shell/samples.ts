// The sample grooms (public/samples/manifest.json, generated at setup): a menu, and fetching a sample's bytes.
import { el } from './dom';

export interface SampleEntry { id: string; name: string; file: string; description?: string }

export const DEFAULT_SAMPLE = 'sample_groom';

function base(): string {
  return (import.meta.env?.BASE_URL as string | undefined) ?? '/';
}

export async function fetchManifest(): Promise<SampleEntry[]> {
  const response = await fetch(base() + 'samples/manifest.json');
  if (!response.ok) throw new Error(`the sample list is missing (HTTP ${response.status}); run scripts/setup.sh`);
  const data = (await response.json()) as unknown;
  const list = Array.isArray(data) ? data : (data as { samples?: unknown }).samples;
  if (!Array.isArray(list)) throw new Error('samples/manifest.json is not a list');
  return list.filter((e): e is SampleEntry =>
    typeof e === 'object' && e !== null && typeof (e as SampleEntry).id === 'string' && typeof (e as SampleEntry).file === 'string');
}

export async function fetchSample(entry: SampleEntry): Promise<Uint8Array> {
  const response = await fetch(base() + 'samples/' + entry.file);
  if (!response.ok) throw new Error(`sample "${entry.name ?? entry.id}" could not be fetched (HTTP ${response.status})`);
  return new Uint8Array(await response.arrayBuffer());
}

export class SampleMenu {
  readonly dom = el('label', 'sample-menu');
  readonly select = el('select');
  private entries: SampleEntry[] = [];

  constructor(onPick: (entry: SampleEntry) => void) {
    this.dom.append(el('span', undefined, 'Sample'), this.select);
    this.select.disabled = true;
    this.select.append(this.option('', 'loading…'));
    this.select.addEventListener('change', () => {
      const entry = this.entries.find((e) => e.id === this.select.value);
      if (entry) onPick(entry);
    });
  }

  setEntries(entries: SampleEntry[]): void {
    this.entries = entries;
    this.select.replaceChildren(this.option('', entries.length ? '— choose a sample —' : 'no samples'));
    for (const e of entries) {
      const o = this.option(e.id, e.name || e.id);
      if (e.description) o.title = e.description;
      this.select.append(o);
    }
    this.select.disabled = entries.length === 0;
  }

  /** Show which sample is loaded ('' for a user file). */
  setCurrent(id: string): void {
    this.select.value = this.entries.some((e) => e.id === id) ? id : '';
  }

  find(id: string): SampleEntry | undefined {
    return this.entries.find((e) => e.id === id);
  }

  private option(value: string, text: string): HTMLOptionElement {
    const o = el('option', undefined, text);
    o.value = value;
    return o;
  }
}
