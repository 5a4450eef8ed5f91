// Just enough of the DOM for the app's text panels (web/app/shell: reports, banners) to run in Node: elements
// with children, textContent, attributes, classes, datasets and click listeners. Not a browser: no layout, no
// selectors, no events beyond what a test dispatches. installFakeDom() puts a `document` on globalThis.

type Child = FakeElement | FakeText;

export class FakeText {
  parent: FakeElement | null = null;
  constructor(public data: string) {}
  get textContent(): string { return this.data; }
  remove(): void { this.parent?.removeChild(this); }
}

export class FakeElement {
  readonly tagName: string;
  parent: FakeElement | null = null;
  childNodes: Child[] = [];
  className = '';
  hidden = false;
  disabled = false;
  open = false;
  title = '';
  type = '';
  value = '';
  readonly dataset: Record<string, string> = {};
  readonly style: Record<string, string> = {};
  private readonly attributes = new Map<string, string>();
  private readonly listeners = new Map<string, Array<(event: unknown) => void>>();

  constructor(tag: string) {
    this.tagName = tag.toUpperCase();
  }

  get children(): FakeElement[] { return this.childNodes.filter((c): c is FakeElement => c instanceof FakeElement); }
  get firstChild(): Child | null { return this.childNodes[0] ?? null; }
  get textContent(): string { return this.childNodes.map((c) => c.textContent).join(''); }
  set textContent(text: string) { this.replaceChildren(String(text)); }

  readonly classList = {
    contains: (name: string): boolean => this.className.split(/\s+/).includes(name),
    add: (name: string): void => { if (!this.classList.contains(name)) this.className = `${this.className} ${name}`.trim(); },
    remove: (name: string): void => { this.className = this.className.split(/\s+/).filter((c) => c !== name).join(' '); },
    toggle: (name: string, force?: boolean): boolean => {
      const on = force ?? !this.classList.contains(name);
      if (on) this.classList.add(name); else this.classList.remove(name);
      return on;
    },
  };

  setAttribute(name: string, value: string): void { this.attributes.set(name, String(value)); }
  getAttribute(name: string): string | null { return this.attributes.get(name) ?? null; }
  removeAttribute(name: string): void { this.attributes.delete(name); }

  append(...nodes: Array<Child | string>): void {
    for (const node of nodes) this.insert(node, this.childNodes.length);
  }
  prepend(...nodes: Array<Child | string>): void {
    nodes.forEach((node, i) => this.insert(node, i));
  }
  replaceChildren(...nodes: Array<Child | string>): void {
    for (const c of this.childNodes) c.parent = null;
    this.childNodes = [];
    this.append(...nodes);
  }
  removeChild(child: Child): Child {
    const i = this.childNodes.indexOf(child);
    if (i >= 0) this.childNodes.splice(i, 1);
    child.parent = null;
    return child;
  }
  remove(): void { this.parent?.removeChild(this); }

  addEventListener(type: string, listener: (event: unknown) => void): void {
    this.listeners.set(type, [...(this.listeners.get(type) ?? []), listener]);
  }
  click(): void { for (const l of this.listeners.get('click') ?? []) l({ type: 'click', target: this }); }
  focus(): void {}

  /** Every descendant element (depth first), for finding things in a test. */
  all(): FakeElement[] { return this.children.flatMap((c) => [c, ...c.all()]); }

  private insert(node: Child | string, at: number): void {
    const child = typeof node === 'string' ? new FakeText(node) : node;
    child.parent?.removeChild(child);
    child.parent = this;
    this.childNodes.splice(at, 0, child);
  }
}

/** A global `document` whose createElement makes FakeElements; returns a function that removes it again. */
export function installFakeDom(): () => void {
  const g = globalThis as { document?: unknown };
  const previous = g.document;
  g.document = { createElement: (tag: string) => new FakeElement(tag), body: new FakeElement('body') };
  return () => { g.document = previous; };
}
