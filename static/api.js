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
