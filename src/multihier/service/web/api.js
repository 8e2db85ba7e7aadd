// The service's JSON resources, called with the person's token (kept in sessionStorage).

const KEY = "multihier.token";

export class ApiError extends Error {
  constructor(status, detail) {
    super(detail);
    this.status = status;
  }
}

export function token() {
  return sessionStorage.getItem(KEY);
}

export function keepToken(value) {
  if (value) sessionStorage.setItem(KEY, value);
  else sessionStorage.removeItem(KEY);
}

// The answer of `method path` (JSON body `body`) as data; throws ApiError with the service's
// one-line detail for an error answer, or a line saying the service cannot be reached.
export async function call(path, { method = "GET", body = undefined } = {}) {
  const headers = { Accept: "application/json" };
  const t = token();
  if (t) headers.Authorization = `Bearer ${t}`;
  if (body !== undefined) headers["Content-Type"] = "application/json";
  let answer;
  try {
    answer = await fetch(path, {
      method,
      headers,
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (error) {
    throw new ApiError(0, `the service cannot be reached (${error.message})`);
  }
  if (answer.status === 204) return null;
  let data = null;
  try {
    data = await answer.json();
  } catch {
    data = null;
  }
  if (!answer.ok) {
    const detail = data && typeof data.detail === "string" ? data.detail : answer.statusText;
    throw new ApiError(answer.status, `${answer.status}: ${detail}`);
  }
  return data;
}

export const q = encodeURIComponent;
