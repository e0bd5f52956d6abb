// HTTP client for the granular service (docs/design.md §3, shapes in API_SHAPES.md).
// Every request carries the bearer token once one has been entered; a 401 asks for the token
// (once, shared by all requests waiting at that moment) and retries.

const TOKEN_KEY = "granular.token";

export class ApiError extends Error {
  constructor(status, message, path) {
    super(message);
    this.status = status;
    this.path = path ?? "";
  }
}

let tokenPrompt = null; // the pending "please enter the token" promise, shared by concurrent 401s

function storedToken() {
  return sessionStorage.getItem(TOKEN_KEY) ?? "";
}

// Shows the token form and resolves with what the user entered.
function askForToken(rejected) {
  if (tokenPrompt) return tokenPrompt;
  const dialog = document.getElementById("token-dialog");
  const form = document.getElementById("token-form");
  const input = document.getElementById("token-input");
  const note = document.getElementById("token-note");
  note.textContent = rejected
    ? "The server rejected this token. Enter it again."
    : "This server requires a bearer token.";
  dialog.hidden = false;
  input.value = "";
  input.focus();
  tokenPrompt = new Promise((resolve) => {
    form.addEventListener(
      "submit",
      (event) => {
        event.preventDefault();
        const token = input.value.trim();
        sessionStorage.setItem(TOKEN_KEY, token);
        dialog.hidden = true;
        tokenPrompt = null;
        resolve(token);
      },
      { once: true },
    );
  });
  return tokenPrompt;
}

// The last answer to each conditional GET: {etag, payload}. A later GET of the same path sends
// If-None-Match and gets 304 without a body while the server's data is unchanged.
const validated = new Map();

async function request(method, path, body, asText = false, conditional = false) {
  for (let attempt = 0; ; ++attempt) {
    const token = storedToken();
    const headers = {};
    if (token) headers.Authorization = `Bearer ${token}`;
    if (body !== undefined) headers["Content-Type"] = "application/json";
    const known = conditional ? validated.get(path) : undefined;
    if (known) headers["If-None-Match"] = known.etag;
    // With an If-None-Match of our own and no-store, the browser hands the 304 to us as is.
    const response = await fetch(path, { method, headers, body, cache: "no-store" });
    if (response.status === 401 && attempt < 5) {
      await askForToken(token !== "");
      continue;
    }
    if (known && response.status === 304) return { changed: false, value: known.payload };
    const text = await response.text();
    if (asText && response.ok) return text;
    let payload = null;
    try {
      payload = text ? JSON.parse(text) : null;
    } catch {
      payload = null;
    }
    if (!response.ok) {
      const message = payload?.error ?? (text || `${response.status} ${response.statusText}`);
      throw new ApiError(response.status, message, payload?.path);
    }
    if (conditional) {
      const etag = response.headers.get("ETag");
      if (etag) validated.set(path, { etag, payload });
      else validated.delete(path);
      return { changed: true, value: payload };
    }
    return payload;
  }
}

export const api = {
  get: (path) => request("GET", path),
  getText: (path) => request("GET", path, undefined, true),
  // {changed, value}: changed false (a 304, no body) when the answer is the one got last time.
  getIfChanged: (path) => request("GET", path, undefined, false, true),
  // The body is sent as the user typed it, so the server's error paths refer to their text.
  post: (path, bodyText = "{}") => request("POST", path, bodyText),
};
