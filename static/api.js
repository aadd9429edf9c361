// Calls to the workbench's JSON API. Every failure becomes an ApiError carrying the
// server's message and the request field at fault, so the page can show it.
export class ApiError extends Error {
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field || '';
  }
}

async function parse(response) {
  const text = await response.text();
  let body = null;
  try { body = text ? JSON.parse(text) : null; } catch { body = null; }
  if (!response.ok) {
    const message = body && body.error ? body.error : `HTTP ${response.status}: ${text.slice(0, 200)}`;
    throw new ApiError(response.status, message, body && body.field);
  }
  if (body === null) throw new ApiError(response.status, 'the server answered with something that is not JSON');
  return body;
}

export async function getJson(path) {
  return parse(await fetch(path, { headers: { Accept: 'application/json' } }));
}

export async function postJson(path, payload) {
  return parse(await fetch(path, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
    body: JSON.stringify(payload),
  }));
}

// base64 -> bytes.
function bytesOf(base64) {
  const text = atob(base64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) out[i] = text.charCodeAt(i);
  return out;
}

// A predict reply's per-step states arrive as float32 columns (web/json_views.h: one column
// per field over all candidates of a list, its bytes split into four planes, base64):
// rebuilt here as Float32Arrays and attached to each candidate as `states` views, so the
// rest of the page reads c.states.x[i] whatever the encoding.
export function attachStates(reply) {
  const fields = reply.state_columns ? reply.state_columns.fields : [];
  for (const list of ['feasible', 'rejected']) {
    const block = reply[`${list}_states`];
    const candidates = reply[`${list}_candidates`];
    if (!block || !candidates) continue;
    const total = block.steps.reduce((a, b) => a + b, 0);
    const columns = {};
    for (const name of fields) {
      const planes = bytesOf(block.columns[name]);
      const bytes = new Uint8Array(total * 4);
      for (let b = 0; b < 4; ++b) {
        const plane = planes.subarray(b * total, (b + 1) * total);
        for (let i = 0; i < total; ++i) bytes[i * 4 + b] = plane[i];
      }
      columns[name] = new Float32Array(bytes.buffer);
    }
    let offset = 0;
    candidates.forEach((c, k) => {
      const n = block.steps[k];
      c.states = {};
      for (const name of fields) c.states[name] = columns[name].subarray(offset, offset + n);
      offset += n;
    });
  }
  return reply;
}

export async function predict(body, { signal } = {}) {
  const response = await fetch('/api/predict', {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
    body: JSON.stringify(body),
    signal,
  });
  return attachStates(await parse(response));
}
