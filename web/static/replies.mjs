// The module's one reply convention, in JavaScript: every call of the bound Session returns
// {error, value} (web/bindings.cpp). `unwrap` turns a reply into plain data, or throws an Error
// carrying the core's message; `plain` turns embind values into data a worker can post (a bound
// vector into an array, freed; NaN and infinities into null). Used by the worker and the tests.

/// Embind values as plain data.
export function plain(value) {
  if (typeof value === 'number') return Number.isFinite(value) ? value : null;
  if (value === null || typeof value !== 'object') return value;
  if (typeof value.size === 'function' && typeof value.get === 'function') {
    const out = [];
    for (let i = 0; i < value.size(); ++i) out.push(plain(value.get(i)));
    value.delete();
    return out;
  }
  if (Array.isArray(value)) return value.map(plain);
  const out = {};
  for (const [key, field] of Object.entries(value)) out[key] = plain(field);
  return out;
}

/// The value of a reply, or a thrown Error with its message.
export function unwrap(reply) {
  const value = plain(reply.value);
  if (reply.error) throw new Error(reply.error);
  return value;
}

/// A bound Session whose methods return plain values or throw (delete() frees it).
export function sessionApi(raw) {
  return new Proxy(raw, {
    get: (target, name) => {
      if (name === 'delete' || typeof target[name] !== 'function') return target[name]?.bind?.(target) ?? target[name];
      return (...args) => unwrap(target[name](...args));
    },
  });
}
