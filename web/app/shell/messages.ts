// Error and notice banners: dismissable, stacked at the top of the viewport, text only. Repeating the same
// message refreshes the existing banner instead of stacking duplicates.
import { el } from './dom';

export type MessageKind = 'error' | 'warning' | 'info';

export class Messages {
  readonly dom = el('div', 'messages');
  private byText = new Map<string, HTMLDivElement>();

  constructor() {
    this.dom.setAttribute('role', 'status');
    this.dom.setAttribute('aria-live', 'polite');
  }

  /** Show a message; info messages fade after `timeoutMs` (0 = stay). Returns a function that dismisses it. */
  show(text: string, kind: MessageKind = 'error', timeoutMs = kind === 'info' ? 4000 : 0): () => void {
    this.byText.get(text)?.remove();
    const box = el('div', `message message-${kind}`);
    box.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    const body = el('span', 'message-text', text);
    const close = el('button', 'message-close', '×');
    close.type = 'button';
    close.title = 'Dismiss';
    close.setAttribute('aria-label', 'Dismiss message');
    const dismiss = (): void => {
      box.remove();
      if (this.byText.get(text) === box) this.byText.delete(text);
    };
    close.addEventListener('click', dismiss);
    box.append(body, close);
    this.dom.append(box);
    this.byText.set(text, box);
    if (timeoutMs > 0) setTimeout(dismiss, timeoutMs);
    return dismiss;
  }

  error(text: string): () => void {
    return this.show(text, 'error');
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
