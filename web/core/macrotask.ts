// A macrotask tick: setImmediate in Node, a MessageChannel round trip in browsers and workers (setTimeout(0) is
// clamped to ≥ 4 ms after a few nestings; a channel message is not). The worker's groom loop yields with it between
// tubes; the main thread between slices of a merge, so input and frames get their turn.
let channel: MessageChannel | null = null;
const waiting: Array<() => void> = [];
export function macrotask(): Promise<void> {
  if (typeof setImmediate === 'function') return new Promise((resolve) => setImmediate(resolve));
  if (!channel) {
    channel = new MessageChannel();
    channel.port1.onmessage = () => waiting.shift()?.();
  }
  const port = channel.port2;
  return new Promise((resolve) => {
    waiting.push(resolve);
    port.postMessage(0);
  });
}
