// Error and notice banners: dismissable, stacked at the top of the viewport, text only. Repeating the same
// message refreshes the existing banner instead of stacking duplicates. A banner may belong to a scope (e.g.
// MESH_SCOPE: it is about the mesh on screen), and dismissScope() clears that scope's banners when it ends.
import { el } from './dom';

export type MessageKind = 'error' | 'warning' | 'info';

/** Banners about the open mesh and its grooms: dismissed when another mesh opens. */
export const MESH_SCOPE = 'mesh';

export interface MessageOptions {
  /** Fade after this long (0 = stay); info messages default to 4 s, the rest stay. */
  timeoutMs?: number;
  scope?: string;
}

/** What the rest of the app needs of the banners (Messages implements it; tests may record instead). */
export interface Notices {
  show(text: string, kind?: MessageKind, options?: number | MessageOptions): () => void;
  error(text: string, options?: MessageOptions): () => void;
  dismissScope(scope: string): void;
}

export class Messages implements Notices {
  readonly dom = el('div', 'messages');
  private byText = new Map<string, { box: HTMLDivElement; scope?: string; dismiss: () => void }>();

  constructor() {
    this.dom.setAttribute('role', 'status');
    this.dom.setAttribute('aria-live', 'polite');
  }

  /** Show a message (options: a timeout in ms, or timeout and scope). Returns a function that dismisses it. */
  show(text: string, kind: MessageKind = 'error', options: number | MessageOptions = {}): () => void {
    const { timeoutMs = kind === 'info' ? 4000 : 0, scope } = typeof options === 'number' ? { timeoutMs: options } : options;
    this.byText.get(text)?.dismiss();
    const box = el('div', `message message-${kind}`);
    box.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    const body = el('span', 'message-text', text);
    const close = el('button', 'message-close', '×');
    close.type = 'button';
    close.title = 'Dismiss';
    close.setAttribute('aria-label', 'Dismiss message');
    const dismiss = (): void => {
      box.remove();
      if (this.byText.get(text)?.box === box) this.byText.delete(text);
    };
    close.addEventListener('click', dismiss);
    box.append(body, close);
    this.dom.append(box);
    this.byText.set(text, { box, scope, dismiss });
    if (timeoutMs > 0) setTimeout(dismiss, timeoutMs);
    return dismiss;
  }

  error(text: string, options: MessageOptions = {}): () => void {
    return this.show(text, 'error', options);
  }

  /** Dismiss every banner of this scope. */
  dismissScope(scope: string): void {
    for (const entry of [...this.byText.values()]) if (entry.scope === scope) entry.dismiss();
  }

  clear(): void {
    this.dom.replaceChildren();
    this.byText.clear();
  }

  /** The texts on screen (for tests and automation). */
  texts(): string[] {
    return [...this.byText.keys()];
  }
}
