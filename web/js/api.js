// The REST API, as the page uses it. Every request that changes something carries the per-launch
// token that the server wrote into index.html (meta toonlab-token); reads need none.

const meta = document.querySelector('meta[name="toonlab-token"]');
export const token = meta ? meta.content : "";
export const tokenMissing = !token || token.includes("{{");

export class ApiError extends Error {
  constructor(status, detail) {
    super(describeError(status, detail));
    this.status = status;
    this.detail = detail;
  }
}

async function request(method, url, { body, headers = {}, write = false } = {}) {
  const init = { method, headers: { ...headers } };
  if (write) init.headers["X-Toonlab-Token"] = token;
  if (body !== undefined) init.body = body;
  const reply = await fetch(url, init);
  if (!reply.ok) {
    let detail = reply.statusText;
    try {
      detail = (await reply.json()).detail ?? detail;
    } catch {
      /* not JSON: keep the status text */
    }
    throw new ApiError(reply.status, detail);
  }
  return reply;
}

export const getJSON = async (url) => (await request("GET", url)).json();
export const getText = async (url) => (await request("GET", url)).text();

/** A read that takes a JSON body (a preset): no token, nothing changes; the reply. */
export async function postBody(url, body) {
  return request("POST", url, {
    body: JSON.stringify(body),
    headers: { "Content-Type": "application/json" },
  });
}

export async function postJSON(url, body) {
  return (await postBody(url, body)).json();
}

/** POST /api/render?QUERY with the preset as the body; the reply (an ApiError if refused). */
export const renderPreset = (preset, query) =>
  postBody(`/api/render?${new URLSearchParams(query)}`, preset);

export async function putPreset(name, preset) {
  const reply = await request("PUT", `/api/presets/${encodeURIComponent(name)}`, {
    body: JSON.stringify(preset),
    headers: { "Content-Type": "application/json" },
    write: true,
  });
  return { created: reply.status === 201, preset: await reply.json() };
}

export async function deletePreset(name) {
  await request("DELETE", `/api/presets/${encodeURIComponent(name)}`, { write: true });
}

export async function uploadMesh(file) {
  const reply = await request("POST", `/api/meshes?filename=${encodeURIComponent(file.name)}`, {
    body: file,
    headers: { "Content-Type": "application/octet-stream" },
    write: true,
  });
  return reply.json();
}

export async function uploadImage(file) {
  const reply = await request("POST", `/api/images?filename=${encodeURIComponent(file.name)}`, {
    body: file,
    headers: { "Content-Type": "application/octet-stream" },
    write: true,
  });
  return reply.json();
}

const fieldError = (e) => `${(e.loc || []).filter((p) => p !== "body").join(".") || "preset"}: ${e.msg}`;

/** One line a person can act on, from the API's error shape ({error, message, errors}) or the
 * stream's (a list of validation errors). */
export function describeError(status, detail) {
  if (Array.isArray(detail)) return detail.map(fieldError).join("\n");
  if (detail && typeof detail === "object") {
    if (Array.isArray(detail.errors) && detail.errors.length) {
      return detail.errors
        .map((e) => (e.file ? `${e.file}:${e.line ?? "?"}: ${e.message}` : e.loc ? fieldError(e) : e.msg || e.message))
        .join("\n");
    }
    return detail.message || detail.error || JSON.stringify(detail);
  }
  return `${status ? `${status} ` : ""}${detail ?? "request failed"}`;
}
