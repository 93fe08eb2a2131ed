// Shared harness for the browser tests: serves web/dist with `vite preview` (the same
// server the start command uses) or any folder with a plain static server (optionally
// with CORS, as a CDN), launches Debian's Chromium through playwright-core, and records
// every console error, page error and failed request so a test can assert none.
import { mkdirSync } from 'node:fs';
import { after, before } from 'node:test';
import { fileURLToPath } from 'node:url';
import { PNG } from 'pngjs';
import { chromium } from 'playwright-core';
import { preview } from 'vite';
import { serve } from '../../bench/serve.mjs';

export const root = fileURLToPath(new URL('../../', import.meta.url));
export const outDir = `${root}test-output`;
mkdirSync(outDir, { recursive: true });

export async function startServer() {
  const server = await preview({
    configFile: `${root}web/vite.config.ts`,
    logLevel: 'warn',
    // Not 5173: the tests must not collide with a start command left running.
    preview: { host: '127.0.0.1', port: 5273, strictPort: false, open: false },
  });
  const url = server.resolvedUrls.local[0];
  return { url, close: () => new Promise((r) => server.httpServer.close(r)) };
}

/** Serves folder `dir` on 127.0.0.1 (a free port), as it is (no compression, no
 * Cache-Control, so that every fetch of a file reaches the server), every response with
 * `Access-Control-Allow-Origin: *` when `cors` (as a CDN sends), and each request's path in
 * `requests`. The benchmark's server (bench/serve.mjs). */
export async function staticServer(dir, { cors = false } = {}) {
  const s = await serve({ root: dir, gzip: false, cache: false, cors });
  return {
    url: s.url,
    get requests() {
      return s.stats().map((r) => r.path);
    },
    close: s.close,
  };
}

export async function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
      '--disable-quic',
    ],
  });
}

/** A page whose problems are collected: console errors, uncaught errors, failed or
 * non-2xx/3xx requests. */
export async function watchedPage(browser, options = {}) {
  const context = await browser.newContext(options);
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => {
    if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  // Workers' errors reach the page as worker console messages.
  page.on('worker', (w) => w.on('console', (m) => m.type() === 'error' && problems.push(`worker error: ${m.text()}`)));
  return { page, context, problems };
}

/** Waits until the element's data-state is one of `states`; throws with its error. */
export async function waitState(page, selector, states, timeout = 30000) {
  await page.waitForFunction(
    ([sel, st]) => {
      const e = document.querySelector(sel);
      const s = e?.getAttribute('data-state');
      return s === 'error' || st.includes(s);
    },
    [selector, states],
    { timeout, polling: 100 },
  );
  const state = await page.getAttribute(selector, 'data-state');
  if (state === 'error') throw new Error(`${selector} failed: ${await page.getAttribute(selector, 'data-error')}`);
  return state;
}

export const num = async (page, selector, attr) => Number(await page.getAttribute(selector, attr));

/** Decodes a PNG and counts its distinct colours and the pixels within `tol` of each
 * given colour. */
export function pngStats(buffer, colours = {}, tol = 8) {
  const png = PNG.sync.read(buffer);
  const seen = new Set();
  const counts = Object.fromEntries(Object.keys(colours).map((k) => [k, 0]));
  const d = png.data;
  for (let i = 0; i < d.length; i += 4) {
    seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    for (const [k, [r, g, b]] of Object.entries(colours)) {
      if (Math.abs(d[i] - r) <= tol && Math.abs(d[i + 1] - g) <= tol && Math.abs(d[i + 2] - b) <= tol) counts[k]++;
    }
  }
  return { width: png.width, height: png.height, distinct: seen.size, counts };
}

/** Waits until the element has no replay or run-to-the-end under way (`data-busy`). */
export async function settled(page, selector, timeout = 30000) {
  await page.waitForFunction((sel) => !document.querySelector(sel).hasAttribute('data-busy'), selector, {
    timeout,
    polling: 20,
  });
}

/** Main-thread responsiveness: records the longest gap between animation frames until
 * `stopGapProbe`, which returns it in milliseconds. */
export async function startGapProbe(page) {
  await page.evaluate(() => {
    window.__gaps = { max: 0, last: performance.now(), on: true };
    const tick = () => {
      const now = performance.now();
      window.__gaps.max = Math.max(window.__gaps.max, now - window.__gaps.last);
      window.__gaps.last = now;
      if (window.__gaps.on) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
}

export async function stopGapProbe(page) {
  return page.evaluate(() => ((window.__gaps.on = false), window.__gaps.max));
}

/** The visible text of a widget's shadow root (its fault, warnings, readouts). */
export const shadowText = (page, selector, inner = ':host') =>
  page.locator(selector).evaluate((host, sel) => {
    const el = sel === ':host' ? host.shadowRoot : host.shadowRoot.querySelector(sel);
    if (!el) return null;
    if (el.innerText !== undefined) return el.innerText;
    return [...el.children].filter((c) => c.localName !== 'style').map((c) => c.innerText).join('\n');
  }, inner);

/** Clicks a button inside a widget's shadow root by its visible text. */
export async function clickButton(page, host, text) {
  await page.locator(host).getByRole('button', { name: text, exact: true }).click();
}

/** Installed before the page's scripts: while `window.__breakWorkers` is set, every
 * worker dies as it starts (terminated at once, then the error event a crash delivers).
 * Pass it to `context.addInitScript`: it runs in the page, so it uses nothing from here. */
export function breakableWorkers() {
  const Real = window.Worker;
  window.__breakWorkers = true;
  window.Worker = class extends Real {
    constructor(...args) {
      super(...args);
      if (window.__breakWorkers) {
        this.terminate();
        setTimeout(() => this.dispatchEvent(new ErrorEvent('error', { message: 'simulated crash' })), 20);
      }
    }
  };
}

/** Waits until run `run` of the element (its `data-<run>-state`, the run's attribute in its
 * definition: `monte-carlo`, `pool`, `sweep`, …) is one of `states`; throws with the
 * element's error if it shows a fault instead. */
export async function waitRun(page, selector, run, states, timeout = 30000) {
  await page.waitForFunction(
    ([sel, r, st]) => {
      const e = document.querySelector(sel);
      return e?.getAttribute('data-state') === 'error' || st.includes(e?.getAttribute(`data-${r}-state`));
    },
    [selector, run, states],
    { timeout, polling: 100 },
  );
  const state = await page.getAttribute(selector, `data-${run}-state`);
  if (!states.includes(state)) throw new Error(`${selector} failed: ${await page.getAttribute(selector, 'data-error')}`);
  return state;
}

/** The rules the audit applies: WCAG 2.0, 2.1 and 2.2 at levels A and AA, and axe's best practices. */
export const AXE_TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22a', 'wcag22aa', 'best-practice'];

/** axe-core's audit of `selectors` (the widgets: axe reads their open shadow roots too):
 * its violations, each as "rule: target (summary)". */
export async function axeViolations(page, selectors) {
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.addScriptTag({ path: `${root}node_modules/axe-core/axe.min.js` });
  const violations = await page.evaluate(
    async ([sel, tags]) => {
      const r = await window.axe.run({ include: sel.map((s) => [s]) }, { runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'] });
      return r.violations.flatMap((v) => v.nodes.map((n) => `${v.id}: ${JSON.stringify(n.target)} (${n.failureSummary?.split('\n').slice(1).join(' ') ?? v.help})`));
    },
    [selectors, AXE_TAGS],
  );
  return violations;
}

/** One server of the chapter's built page and one Chromium, shared by the tests of the file
 * that calls this at its top level: it registers the file's `before` hook (start both, then
 * run `setUp(session)` if given: a file's own preparation, which must come after) and its
 * `after` hook (close both). Read `browser` and `url` inside tests or `setUp`. */
export function chapterSession(setUp) {
  const held = { server: null, browser: null };
  const session = {
    get browser() {
      return held.browser;
    },
    get url() {
      return held.server.url;
    },
  };
  before(async () => {
    held.server = await startServer();
    held.browser = await launch();
    await setUp?.(session);
  });
  after(async () => {
    await held.browser?.close();
    await held.server?.close();
  });
  return session;
}
