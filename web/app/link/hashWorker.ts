// SHA-256 of a Blob (a dropped File, a stored mesh) off the main thread: digesting a 60 MB mesh took 120–600 ms
// of the page's main thread, twice per open (the link's fingerprint, then the mesh store's key).
// Message in: a Blob. Message out: { hex } or { error }.
const scope = self as unknown as { postMessage(message: unknown): void; onmessage: ((event: MessageEvent<Blob>) => void) | null };

scope.onmessage = async (event) => {
  try {
    const digest = await crypto.subtle.digest('SHA-256', await event.data.arrayBuffer());
    scope.postMessage({ hex: [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('') });
  } catch (error) {
    scope.postMessage({ error: error instanceof Error ? error.message : String(error) });
  }
};
