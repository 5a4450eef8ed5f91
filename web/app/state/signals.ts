// A minimal typed signal (the three.js editor's `signals` pattern): add a listener, dispatch a value.
export type Listener<T> = (value: T) => void;

export class Signal<T = void> {
  private listeners = new Set<Listener<T>>();

  add(listener: Listener<T>): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  remove(listener: Listener<T>): void {
    this.listeners.delete(listener);
  }

  /** Whether anyone listens (a value costly to build need not be built for nobody). */
  get listened(): boolean {
    return this.listeners.size > 0;
  }

  dispatch(value: T): void {
    for (const listener of [...this.listeners]) {
      try {
        listener(value);
      } catch (error) {
        // One broken listener must not stop the others (or the groom): report and go on.
        console.error('signal listener failed', error);
      }
    }
  }
}
