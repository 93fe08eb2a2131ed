// The package's two wasm modules, each fetched, compiled and instantiated once per page:
// every widget awaits the same promise, so a binary is fetched once however many widgets
// a page embeds, and they all share one instance — the one `import init from 'ekf-slam'`
// (or `'ekf-slam/runs'`) gives a course page's own code, since the widgets import the
// package's modules rather than copies of them.
//
// - `filter` (pkg/ekf_slam_bg.wasm): the filter and the four labs, what every widget draws
//   with first.
// - `runs` (pkg/runs/ekf_slam_runs_bg.wasm): the exercises' long runs (seed pool, sweeps,
//   figure table) and the real-data replay, fetched only when one of them is asked for.
//
// Workers cannot share an instance (each has its own global scope); they get the compiled
// module in their first message and instantiate it without fetching anything, which is
// what lets them run when the widgets are served from another origin.
import { FaultError, errorMessage, fetchFile } from './faults';
import { GLUE, type Ekf, type Modules, type Runs } from './glue';

export type { Ekf, Modules, Runs };

/** What a reader is told does not work when a module does not load. */
const WHAT: { [M in keyof Modules]: string } = {
  filter: 'The filter could not be loaded.',
  runs: 'The exercises’ long runs and the real-data replay could not be loaded.',
};

/** Each module's binary, beside its JavaScript module. */
const URLS: { [M in keyof Modules]: () => URL } = {
  filter: () => new URL('../../pkg/ekf_slam_bg.wasm', import.meta.url),
  runs: () => new URL('../../pkg/runs/ekf_slam_runs_bg.wasm', import.meta.url),
};

const compiled: { [M in keyof Modules]?: Promise<WebAssembly.Module> } = {};
const ready: { [M in keyof Modules]?: Promise<unknown> } = {};

/** Fetches and compiles a module's binary (once). Rejects with a `FaultError` of kind
 * `file` (the page was opened from a file) or `wasm` (the binary did not load). */
export function wasmModule(name: keyof Modules): Promise<WebAssembly.Module> {
  let p = compiled[name];
  if (!p) {
    const fresh = compile(name);
    // A failed fetch is tried again by the next caller (a widget's retry, the next job).
    fresh.catch(() => {
      if (compiled[name] === fresh) delete compiled[name];
    });
    p = compiled[name] = fresh;
  }
  return p;
}

/** A module, instantiated (once). Rejects as `wasmModule` does. */
function instantiate<M extends keyof Modules>(name: M): Promise<Modules[M]> {
  // wasm-bindgen's init is called at once with the module still compiling, so a page's
  // own `init()` made after it waits for this same instance instead of fetching the
  // binary again; made before, it is that one the widgets get.
  const glue = GLUE[name];
  const p: Promise<unknown> = (ready[name] ??= glue.init({ module_or_path: wasmModule(name) }).then(
    () => glue.exports,
    (e: unknown) => {
      if (ready[name] === p) delete ready[name];
      throw e instanceof FaultError ? e : wasmFault(name, `it did not start: ${errorMessage(e)}`, e);
    },
  ));
  return p as Promise<Modules[M]>;
}

/** A module of the package, instantiated once per page (see `initWasm`, `initRuns`). */
export function instance<M extends keyof Modules>(name: M): Promise<Modules[M]> {
  return instantiate(name);
}

/** The package's main module (the filter and the labs), instantiated once per page. */
export function initWasm(): Promise<Ekf> {
  return instantiate('filter');
}

/** The package's runs module (the long runs and the real-data replay), instantiated once
 * per page, on the first call. */
export function initRuns(): Promise<Runs> {
  return instantiate('runs');
}


function wasmFault(name: keyof Modules, detail: string, cause?: unknown): FaultError {
  const url = URLS[name]();
  const file = url.pathname.split('/').pop();
  // A dev server that pre-bundled the package (Vite's optimizeDeps) serves its modules
  // from a cache folder without the files beside them: say what the page's author can do.
  const prebundled = /\/(\.vite\/deps|\.vitepress\/cache|node_modules\/\.vite)\//.test(url.pathname);
  const todo = prebundled
    ? 'The page’s dev server bundled the ekf-slam package away from its WebAssembly file: its author should add `optimizeDeps: { exclude: [\'ekf-slam\'] }` to the Vite (or VitePress `vite`) config.'
    : `Reload the page. If this keeps happening, tell the page’s author that the widgets’ WebAssembly file (${file}) is missing or not served.`;
  return new FaultError({ kind: 'wasm', what: WHAT[name], todo, detail: `${url.href}: ${detail}` }, cause);
}

async function compile(name: keyof Modules): Promise<WebAssembly.Module> {
  const url = URLS[name]();
  if (typeof location !== 'undefined' && location.protocol === 'file:') {
    throw new FaultError({
      kind: 'file',
      what: 'This page was opened as a file, and the widgets need it served over http.',
      todo: 'Serve the folder holding the page and open it from there — for instance run `python3 -m http.server` in it and open http://localhost:8000/; in the ekf-slam repository `bash scripts/start.sh` does it.',
      detail: `opened from ${location.href}`,
    });
  }
  const res = await fetchFile(url, (detail, cause) => wasmFault(name, detail, cause));
  try {
    if (res.headers.get('Content-Type')?.startsWith('application/wasm')) return await WebAssembly.compileStreaming(res);
    // Served under another MIME type: compile from the bytes.
    return await WebAssembly.compile(await res.arrayBuffer());
  } catch (e) {
    throw wasmFault(name, `it is not a valid WebAssembly module (${errorMessage(e)})`, e);
  }
}
