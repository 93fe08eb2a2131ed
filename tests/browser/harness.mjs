// Shared harness for the browser tests: serves web/dist with `vite preview` (the same
// server the start command uses), launches Debian's Chromium through playwright-core, and
// records every console error, page error and failed request so a test can assert none.
import { mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { PNG } from 'pngjs';
import { chromium } from 'playwright-core';
import { preview } from 'vite';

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

/** Clicks a button inside a widget's shadow root by its visible text. */
export async function clickButton(page, host, text) {
  await page.locator(host).getByRole('button', { name: text, exact: true }).click();
}
