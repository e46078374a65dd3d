// The HTTP API client: plain fetch, RFC 9457 problem documents turned into ApiError, jobs followed
// through their Server-Sent Events stream.

/** An error answered by the API (or by the network), carrying the problem document as it came. */
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.title || `HTTP ${status}`);
    this.status = status;
    /** The problem document (`title`, `detail`, and whatever fields the service adds: path, frame...). */
    this.problem = problem;
  }
}

const JSON_TYPES = ['application/json', 'application/problem+json'];

async function parseError(res) {
  const type = res.headers.get('content-type') || '';
  let problem = { title: `HTTP ${res.status} ${res.statusText}`.trim(), status: res.status };
  try {
    if (JSON_TYPES.some((t) => type.includes(t)) || type.includes('+json')) {
      problem = { status: res.status, ...(await res.json()) };
    } else {
      const text = await res.text();
      if (text) problem.detail = text.slice(0, 2000);
    }
  } catch (_) {
    // The body was not what its content type said; keep the status line.
  }
  return new ApiError(res.status, problem);
}

/** Where the page keeps the API key the user gave (this browser only). */
const KEY_STORE = 'signmotion.apiKey';

function storedKey() {
  try {
    return localStorage.getItem(KEY_STORE) || '';
  } catch (_) {
    return ''; // storage disabled: no key
  }
}

/** The API key writes are sent with ('' for none). */
export function apiKey() {
  return storedKey();
}

/** Keeps `key` for later writes (trimmed; '' forgets it). */
export function setApiKey(key) {
  const k = String(key || '').trim();
  try {
    if (k) localStorage.setItem(KEY_STORE, k);
    else localStorage.removeItem(KEY_STORE);
  } catch (_) {
    // storage disabled: the key lasts as long as the field
  }
  memoryKey = k;
}

let memoryKey = storedKey();

/** Fetches `path` and returns `{status, headers, body}` for 2xx answers; throws ApiError otherwise.
 *  Writes (every method but GET) carry the API key, when one is set, as `Authorization: Bearer`. */
export async function request(path, { method = 'GET', body, headers = {}, accept = 'application/json' } = {}) {
  let res;
  const auth = method !== 'GET' && memoryKey ? { Authorization: `Bearer ${memoryKey}` } : {};
  try {
    res = await fetch(path, { method, body, headers: { Accept: accept, ...auth, ...headers } });
  } catch (e) {
    throw new ApiError(0, { title: 'The service cannot be reached', detail: String(e.message || e) });
  }
  if (!res.ok) throw await parseError(res);
  const type = res.headers.get('content-type') || '';
  let data = null;
  if (res.status !== 204) data = type.includes('json') ? await res.json() : await res.text();
  return { status: res.status, headers: res.headers, body: data };
}

export const getJson = async (path) => (await request(path)).body;

/** The items of a list answer, whatever the service calls them. */
export function listItems(body, ...names) {
  if (Array.isArray(body)) return body;
  for (const n of [...names, 'items', 'data', 'results']) if (body && Array.isArray(body[n])) return body[n];
  return [];
}

export const api = {
  /** One page of the dictionary (the service pages by `limit` 1-100 and `offset`). */
  signs: ({ q = '', language = '', tag = '', limit = 100, offset = 0 } = {}) => {
    const p = new URLSearchParams();
    if (q) p.set('q', q);
    if (language) p.set('language', language);
    if (tag) p.set('tag', tag);
    p.set('limit', String(limit));
    if (offset) p.set('offset', String(offset));
    return getJson(`/v1/signs?${p}`);
  },
  /** Every sign matching the filters, page after page: `{items, total}`. */
  allSigns: async (filters = {}) => {
    const items = [];
    let total = Infinity;
    while (items.length < total) {
      const body = await api.signs({ ...filters, limit: 100, offset: items.length });
      const page = listItems(body, 'signs');
      total = Number.isFinite(body?.total) ? body.total : items.length + page.length;
      items.push(...page);
      if (!page.length) break;
    }
    return { items, total };
  },
  sign: (slug) => getJson(`/v1/signs/${encodeURIComponent(slug)}`),
  /** 200: the result document; 202: a job computing it (`{status: 202, body: job}`). */
  signTrajectory: (slug, robot, method) => {
    const p = new URLSearchParams();
    if (robot) p.set('robot', robot);
    if (method) p.set('method', method);
    return request(`/v1/signs/${encodeURIComponent(slug)}/trajectory?${p}`);
  },
  robots: () => getJson('/v1/robots'),
  robot: (id) => getJson(`/v1/robots/${encodeURIComponent(id)}`),
  /** The robot's link meshes simplified for display: `{cell, links: [{link, vertices, triangles}]}`. */
  robotMeshes: (id) => getJson(`/v1/robots/${encodeURIComponent(id)}/meshes`),
  postDemonstration: (body, contentType, query = '') =>
    request(`/v1/demonstrations${query ? `?${query}` : ''}`, {
      method: 'POST',
      body,
      headers: { 'Content-Type': contentType },
    }),
  postJob: (job) =>
    request('/v1/jobs', { method: 'POST', body: JSON.stringify(job), headers: { 'Content-Type': 'application/json' } }),
  demonstration: (id) => getJson(`/v1/demonstrations/${encodeURIComponent(id)}`),
  job: (id) => getJson(`/v1/jobs/${encodeURIComponent(id)}`),
  cancelJob: (id) => request(`/v1/jobs/${encodeURIComponent(id)}`, { method: 'DELETE' }),
  jobTrajectory: (id) => getJson(`/v1/jobs/${encodeURIComponent(id)}/trajectory`),
  jobTrajectoryCsv: async (id) =>
    (await request(`/v1/jobs/${encodeURIComponent(id)}/trajectory`, { accept: 'text/csv' })).body,
};

/** The job object of an answer: the body itself or its `job` member. */
export function jobOf(body) {
  if (body && body.job && typeof body.job === 'object') return body.job;
  return body;
}

export const FINAL = new Set(['succeeded', 'failed', 'cancelled']);

/**
 * Follows a job until it ends. `onUpdate(job)` gets every state seen (from the event stream, or from
 * polling when the stream cannot be opened). Resolves with the final job.
 */
export function followJob(id, onUpdate) {
  return new Promise((resolve) => {
    let done = false;
    let last = { id, status: 'queued' };
    const finish = async (job) => {
      if (done) return;
      done = true;
      es && es.close();
      // The final word comes from the job resource itself, so that a stream that dropped its last
      // event still ends with the job's real status and error.
      try {
        job = { ...job, ...jobOf(await api.job(id)) };
      } catch (_) {
        /* keep what the stream said */
      }
      onUpdate(job, 'final');
      resolve(job);
    };
    const take = (data) => {
      let msg;
      try {
        msg = JSON.parse(data);
      } catch (_) {
        return;
      }
      // A stream event is either a whole job or a progress report; merge either into what we know.
      const j = jobOf(msg);
      if (j && (j.status || j.progress)) last = { ...last, ...j };
      else if (j && (j.stage !== undefined || j.round !== undefined)) last = { ...last, progress: j };
      onUpdate(last, 'event');
      if (FINAL.has(last.status)) finish(last);
    };
    let es = null;
    try {
      es = new EventSource(`/v1/jobs/${encodeURIComponent(id)}/events`);
      es.onmessage = (e) => take(e.data);
      for (const name of ['progress', 'status', 'job', 'done', 'end', 'succeeded', 'failed', 'cancelled']) {
        es.addEventListener(name, (e) => {
          take(e.data);
          if (['done', 'end', 'succeeded', 'failed', 'cancelled'].includes(name)) finish(last);
        });
      }
      es.onerror = () => {
        // The server closes the stream when the job ends; EventSource would reconnect, so check the
        // job instead and either finish or keep polling.
        es.close();
        if (!done) poll();
      };
    } catch (_) {
      poll();
    }
    async function poll() {
      while (!done) {
        try {
          const j = jobOf(await api.job(id));
          last = { ...last, ...j };
          onUpdate(last, 'poll');
          if (FINAL.has(last.status)) return finish(last);
        } catch (e) {
          if (e instanceof ApiError && e.status === 404) return finish({ ...last, status: 'failed', error: e.problem });
        }
        await new Promise((r) => setTimeout(r, 500));
      }
    }
  });
}
