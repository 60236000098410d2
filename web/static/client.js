// The page's side of the worker protocol (worker.js): call(cmd, args, onProgress) -> Promise of
// the final reply.
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
const pending = new Map();
let nextId = 0;

worker.onmessage = ({ data }) => {
  const entry = pending.get(data.id);
  if (!entry) return;
  if (data.progress !== undefined) {
    entry.onProgress?.(data.progress);
    return;
  }
  pending.delete(data.id);
  entry.resolve(data);
};

export function call(cmd, args = {}, onProgress = undefined) {
  const id = nextId++;
  return new Promise((resolve) => {
    pending.set(id, { resolve, onProgress });
    worker.postMessage({ id, cmd, args });
  });
}

/// Stops the running training or replication at its next slice.
export const cancel = () => call('cancel');
