// The elements as the platform expects them, checked against what the package says of
// them (its custom-elements.json) on the chapter's page: every attribute observed and
// mirrored by a property with a getter and a setter (nothing else on the class under an
// attribute's name), the read-only properties, the parts and CSS properties found in the
// shadow roots; every attribute's round trip through its property; a property set before
// the element is defined; two copies of the package on one page; and the events each
// element dispatches — the ones its manifest lists and no other, bubbling out of the
// shadow roots, with their details.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { defs } from '../../scripts/attribute-defs.mjs';
import { slam } from '../node/load.mjs';
import { manifest as generate } from '../../scripts/element-docs.mjs';
import { breakableWorkers, chapterSession, clickButton, num, outDir, root, settled, staticServer, waitRun, waitState, watchedPage } from './harness.mjs';

const { ELEMENTS, attributeProperties } = defs;
/** The defaults the package gives where a definition's is null, from the package itself. */
const PACKAGE_DEFAULTS = { seed: slam.defaultLoopSeed(), gate: slam.runDefaults().chapterGate };
const manifest = JSON.parse(readFileSync(`${root}pkg/custom-elements.json`, 'utf8'));
const declarations = manifest.modules.map((m) => m.declarations[0]);
const declarationOf = (tag) => declarations.find((d) => d.tagName === tag);

const chapter = chapterSession();

/** A page of the chapter with every `ekf-*` event recorded where it reaches the document. */
async function recordingPage(init) {
  const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  if (init) await w.context.addInitScript(init);
  await w.context.addInitScript(() => {
    // Every ekf-* event any element dispatches, recorded as it is dispatched (an element
    // that left the page dispatches too, but nothing outside it hears that); and whether it
    // reached a listener on the document, which an event dispatched on the page must.
    window.__events = [];
    const records = new WeakMap();
    const listening = new Set();
    const dispatch = EventTarget.prototype.dispatchEvent;
    EventTarget.prototype.dispatchEvent = function (e) {
      if (!e.type.startsWith('ekf-')) return dispatch.call(this, e);
      if (!listening.has(e.type)) {
        listening.add(e.type);
        document.addEventListener(e.type, (ev) => {
          const r = records.get(ev);
          if (r) r.reachedDocument = true;
        });
      }
      const detail = JSON.parse(JSON.stringify(e.detail ?? null, (k, v) => (k === 'result' ? '[result]' : v)));
      const r = { tag: this.localName, name: e.type, bubbles: e.bubbles, composed: e.composed, connected: this.isConnected, reachedDocument: false, detail };
      records.set(e, r);
      window.__events.push(r);
      return dispatch.call(this, e);
    };
  });
  await w.page.goto(chapter.url);
  for (const el of ELEMENTS) await waitState(w.page, el.tag, ['ready', 'deferred']);
  return w;
}

describe('custom-elements.json', () => {
  test('is what the elements’ definitions give (the package’s manifest is current), and package.json points to it', () => {
    assert.deepEqual(manifest, generate(defs));
    const pkg = JSON.parse(readFileSync(`${root}pkg/package.json`, 'utf8'));
    assert.equal(pkg.customElements, 'custom-elements.json');
    assert.deepEqual(declarations.map((d) => d.tagName), ELEMENTS.map((e) => e.tag));
  });

  test('describes each element as it is: attributes observed, properties with their accessors, parts and CSS properties in the shadow root', async () => {
    const w = await recordingPage();
    for (const d of declarations) {
      const live = await w.page.evaluate((tag) => {
        const el = document.querySelector(tag);
        const cls = customElements.get(tag);
        // The first descriptor of each name on the element's prototype chain, below HTMLElement.
        const found = {};
        for (let p = cls.prototype; p && p !== HTMLElement.prototype; p = Object.getPrototypeOf(p))
          for (const [name, desc] of Object.entries(Object.getOwnPropertyDescriptors(p)))
            if (!(name in found)) found[name] = { get: !!desc.get, set: !!desc.set, method: typeof desc.value === 'function' };
        const parts = [...el.shadowRoot.querySelectorAll('[part]')].flatMap((n) => n.getAttribute('part').split(/\s+/));
        const css = [
          ...[...el.shadowRoot.adoptedStyleSheets].flatMap((s) => [...s.cssRules].map((r) => r.cssText)),
          ...[...el.shadowRoot.querySelectorAll('style')].map((s) => s.textContent),
        ].join('\n');
        const vars = [...css.matchAll(/var\((--ekf-[\w-]+)/g)].map((m) => m[1]);
        return { observed: cls.observedAttributes, found, own: Object.keys(el), parts: [...new Set(parts)], vars: [...new Set(vars)] };
      }, d.tagName);
      assert.deepEqual([...live.observed].sort(), d.attributes.map((a) => a.name).sort(), `${d.tagName}: observed attributes`);
      for (const m of d.members) {
        const f = live.found[m.name];
        assert.ok(f, `${d.tagName}.${m.name} is not on the element`);
        assert.deepEqual(f, { get: true, set: !m.readonly, method: false }, `${d.tagName}.${m.name}: ${JSON.stringify(f)}`);
      }
      // No instance property hides an accessor (a class field of the same name would).
      for (const m of d.members) assert.ok(!live.own.includes(m.name), `${d.tagName} has an own ${m.name}`);
      assert.deepEqual(live.parts.sort(), d.cssParts.map((p) => p.name).sort(), `${d.tagName}: parts`);
      assert.deepEqual(live.vars.sort(), d.cssProperties.map((p) => p.name).sort(), `${d.tagName}: CSS properties`);
    }
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });
});

/** A value of attribute `def` other than its default, as its property takes it. */
function otherValue(def) {
  const t = def.type;
  switch (t.kind) {
    case 'number':
      return def.default === t.max ? t.min : t.max;
    case 'stops':
      return t.values.find((v) => v !== def.default);
    case 'choice':
      return t.values.find((v) => v !== def.default);
    case 'flag':
      return !def.default;
    case 'url':
      return 'data/utias-compact.json?other';
  }
}

describe('properties', () => {
  test('every attribute and alias round-trips through its property: written, reflected, read back, removed', async () => {
    const w = await recordingPage();
    for (const el of ELEMENTS) {
      for (const { attribute, property, def } of attributeProperties(el)) {
        const v = otherValue(def);
        const r = await w.page.evaluate(
          ([tag, attribute, property, canonical, v]) => {
            const e = document.querySelector(tag);
            const out = {};
            e[property] = v;
            out.written = [e.getAttribute(canonical), e.hasAttribute(attribute) && attribute !== canonical, e[property]];
            e[property] = null;
            out.removed = [e.hasAttribute(canonical), e[property]];
            e.setAttribute(attribute, typeof v === 'boolean' ? (v ? '' : 'false') : String(v));
            out.attribute = e[property];
            e.removeAttribute(attribute);
            return out;
          },
          [el.tag, attribute, property, def.name, v],
        );
        const reflected = def.type.kind === 'flag' ? (v ? '' : 'false') : String(v);
        const where = `${el.tag}.${property}`;
        assert.deepEqual(r.written, [reflected, false, v], `${where} = ${v}`);
        // Removed: the default (the package's, known once loaded, for a default it gives).
        const dflt = def.default === null ? PACKAGE_DEFAULTS[def.name] : def.default;
        assert.deepEqual(r.removed, [false, dflt], `${where} = null`);
        assert.equal(r.attribute, v, `${where} from the attribute`);
      }
    }
    // A value the attribute refuses, set as a property, is refused the same way: a warning
    // naming it, and the default in use.
    const refused = await w.page.evaluate(() => {
      const e = document.querySelector('ekf-nees-chart');
      e.runs = 'many';
      const out = [e.runs, e.getAttribute('data-warnings'), e.getAttribute('runs')];
      e.runs = null;
      return [...out, e.getAttribute('data-warnings')];
    });
    assert.deepEqual(refused, [40, 'runs', 'many', null]);
    assert.deepEqual(w.problems, []);
    await w.context.close();
  });

  test('a property set before the element is defined is upgraded; a second copy of the package on the page defines nothing and throws nothing', async () => {
    // Two copies of the package's files, served with CORS, as two CDNs or two bundles would.
    const dir = mkdtempSync(join(outDir, 'tmp', 'ekf-copies-'));
    for (const copy of ['a', 'b']) cpSync(`${root}pkg`, join(dir, copy), { recursive: true });
    writeFileSync(join(dir, 'index.html'), '<!doctype html><link rel="icon" href="data:,"><title>copies</title><body></body>');
    const s = await staticServer(dir, { cors: true });
    try {
      const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await w.page.goto(s.url);
      const r = await w.page.evaluate(async (base) => {
        const lab = document.createElement('ekf-nees-chart');
        lab.runs = 7;
        lab.seed = 9;
        document.body.append(lab);
        const before = [customElements.get('ekf-nees-chart') === undefined, Object.keys(lab).sort()];
        await import(`${base}a/widgets/index.js`);
        const first = customElements.get('ekf-nees-chart');
        await import(`${base}b/widgets/index.js`);
        return { before, same: customElements.get('ekf-nees-chart') === first, props: [lab.runs, lab.seed], attrs: [lab.getAttribute('runs'), lab.getAttribute('seed')], own: ['runs', 'seed'].filter((k) => Object.keys(lab).includes(k)) };
      }, s.url);
      assert.deepEqual(r.before, [true, ['runs', 'seed']]);
      assert.equal(r.same, true, 'the first copy’s element stays defined');
      assert.deepEqual(r.props, [7, 9]);
      assert.deepEqual(r.attrs, ['7', '9']);
      assert.deepEqual(r.own, [], 'no own property left hiding an accessor');
      await waitState(w.page, 'ekf-nees-chart', ['ready']);
      assert.equal(await w.page.locator('ekf-nees-chart').getByLabel('Runs M', { exact: true }).inputValue(), '7');
      assert.deepEqual(w.problems, []);
      await w.context.close();
    } finally {
      await s.close();
      rmSync(dir, { recursive: true, force: true });
    }
  });
});

describe('a strict Content-Security-Policy', () => {
  test('with the policy the README names (no inline styles or scripts), the widgets are styled and run; without worker-src blob: they say so', async () => {
    const dir = mkdtempSync(join(outDir, 'tmp', 'ekf-csp-'));
    cpSync(`${root}pkg`, join(dir, 'pkg'), { recursive: true });
    const page = (workers) => `<!doctype html>
<meta http-equiv="Content-Security-Policy" content="default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src ${workers}; style-src 'self'; img-src 'self' data:">
<link rel="icon" href="data:,"><title>csp</title>
<script type="module" src="pkg/widgets/index.js"></script>
<ekf-nees-chart runs="4"></ekf-nees-chart>`;
    writeFileSync(join(dir, 'index.html'), page('blob:'));
    writeFileSync(join(dir, 'noworker.html'), page("'self'"));
    const s = await staticServer(dir);
    try {
      const w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await w.page.goto(s.url);
      await waitState(w.page, 'ekf-nees-chart', ['ready']);
      // The stylesheet applies: the frame's border and radius, a button's.
      const styled = await w.page.$eval('ekf-nees-chart', (e) => {
        const frame = getComputedStyle(e.shadowRoot.querySelector('.frame'));
        const button = getComputedStyle(e.shadowRoot.querySelector('button'));
        return [frame.borderTopStyle, frame.borderTopLeftRadius, button.borderTopLeftRadius];
      });
      assert.deepEqual(styled, ['solid', '8px', '4px']);
      await clickButton(w.page, 'ekf-nees-chart', 'Run Monte Carlo');
      await waitRun(w.page, 'ekf-nees-chart', 'monte-carlo', ['done'], 60000);
      assert.deepEqual(w.problems, []);
      await w.context.close();

      const n = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
      await n.page.goto(`${s.url}noworker.html`);
      await waitState(n.page, 'ekf-nees-chart', ['ready']);
      await clickButton(n.page, 'ekf-nees-chart', 'Run Monte Carlo');
      await waitState(n.page, 'ekf-nees-chart', ['error']).catch(() => {});
      const text = await n.page.locator('ekf-nees-chart').locator('.fault').innerText();
      assert.match(text, /Content-Security-Policy does not allow its background worker/);
      assert.match(text, /worker-src blob:/);
      await n.context.close();
    } finally {
      await s.close();
      rmSync(dir, { recursive: true, force: true });
    }
  });
});

/** The events recorded on `page` from `tag`. */
const eventsOf = (page, tag) => page.evaluate((t) => window.__events.filter((e) => e.tag === t), tag);

/** Waits until `tag` has dispatched `name` (for run `run`) `count` times in all. */
const untilEvent = (page, tag, name, run, count = 1, timeout = 60000) =>
  page.waitForFunction(
    ([t, n, r, c]) => window.__events.filter((e) => e.tag === t && e.name === n && (r === null || e.detail?.run === r)).length >= c,
    [tag, name, run, count],
    { timeout, polling: 50 },
  );

/** The loop lab's pool button, which names the package's number of seeds. */
const poolButton = (page) => page.locator('ekf-loop-lab').getByRole('button', { name: /^Pool \d+ seeds$/ });

/** Removes the element from the page and puts it back (it stops what it runs). */
const bounce = (page, tag) =>
  page.evaluate((t) => {
    const e = document.querySelector(t);
    const parent = e.parentNode;
    const next = e.nextSibling;
    e.remove();
    parent.insertBefore(e, next);
  }, tag);

/** Run-done events proved where those runs already run in full (each of those files
 * listens for the event and compares its result with the widget's readouts), not here. */
const DONE_ELSEWHERE = {
  'ekf-poisoned-web': 'poisoned-sweeps.test.mjs',
  'ekf-figures': 'figures.test.mjs',
};

describe('events', () => {
  test('each element dispatches the events its manifest lists, and no other; bubbling, composed, with their details', async () => {
    const w = await recordingPage(breakableWorkers);
    const p = w.page;
    await p.evaluate(() => (window.__breakWorkers = false));
    // Shorter runs, so that each finishes quickly.
    await p.evaluate(() => {
      const q = (t) => document.querySelector(t);
      q('ekf-loop-lab').straightLengthM = 2;
      q('ekf-poisoned-web').straightLengthM = 2;
      q('ekf-nees-chart').runs = 1;
      q('ekf-nees-chart').straightLengthM = 2;
      q('ekf-scaling-meter').maxN = 20;
    });

    // The loop lab: a lap, a pool done, a pool stopped by leaving the page.
    const LAB = 'ekf-loop-lab';
    while ((await num(p, LAB, 'data-step')) < (await num(p, LAB, 'data-steps-per-lap'))) {
      await clickButton(p, LAB, '+100 steps');
      await settled(p, LAB);
    }
    await poolButton(p).click();
    await waitRun(p, LAB, 'pool', ['done'], 60000);
    await poolButton(p).click();
    await bounce(p, LAB);
    await waitRun(p, LAB, 'pool', ['stopped']);

    // The NEES chart: a Monte Carlo and a sweep done; a Monte Carlo replaced by another.
    const NEES = 'ekf-nees-chart';
    await clickButton(p, NEES, 'Run Monte Carlo');
    await waitRun(p, NEES, 'monte-carlo', ['done'], 60000);
    await p.locator(NEES).getByLabel('Batches', { exact: true }).selectOption('3');
    await clickButton(p, NEES, 'Sweep loop lengths');
    await waitRun(p, NEES, 'sweep', ['done'], 120000);
    await p.$eval(NEES, (e) => (e.runs = 40));
    await untilEvent(p, NEES, 'ekf-run-progress', 'monteCarlo');
    await p.$eval(NEES, (e) => (e.runs = 1));
    await waitRun(p, NEES, 'monte-carlo', ['done'], 60000);

    // The scaling meter: a measurement done; one restarted by a new limit.
    const METER = 'ekf-scaling-meter';
    await clickButton(p, METER, 'Measure');
    await waitRun(p, METER, 'measurement', ['done'], 60000);
    await p.$eval(METER, (e) => (e.maxN = 1000));
    await clickButton(p, METER, 'Measure');
    await untilEvent(p, METER, 'ekf-run-progress', 'scaling');
    await p.$eval(METER, (e) => (e.maxN = 20));
    await waitRun(p, METER, 'measurement', ['done'], 60000);

    // The poisoned web: a lap; each sweep started, progressing, stopped by leaving the page.
    const WEB = 'ekf-poisoned-web';
    while ((await num(p, WEB, 'data-step')) < (await num(p, WEB, 'data-steps-per-lap'))) {
      await clickButton(p, WEB, '+100 steps');
      await settled(p, WEB);
    }
    for (const [button, run] of [
      ['Sweep gates', 'gateSweep'],
      ['Sweep clutter', 'clutterSweep'],
    ]) {
      // Started, then started again (the first run stops), then stopped by leaving the page.
      await clickButton(p, WEB, button);
      await untilEvent(p, WEB, 'ekf-run-progress', run);
      await clickButton(p, WEB, button);
      await untilEvent(p, WEB, 'ekf-run-stop', run);
      await untilEvent(p, WEB, 'ekf-run-progress', run, 2);
      await bounce(p, WEB);
      await untilEvent(p, WEB, 'ekf-run-stop', run, 2);
    }

    // The figure table: started, progressing, stopped.
    const FIG = 'ekf-figures';
    await p.locator(FIG).getByLabel('Quick (fewer batches)').check();
    await clickButton(p, FIG, 'Compute the table');
    await untilEvent(p, FIG, 'ekf-run-progress', 'figures');
    await clickButton(p, FIG, 'Stop');
    await untilEvent(p, FIG, 'ekf-run-stop', 'figures');

    // The real run: loaded, played to its end, then a run reset part way.
    const REAL = 'ekf-real-data';
    await p.locator(REAL).scrollIntoViewIfNeeded();
    await waitState(p, REAL, ['ready']);
    await clickButton(p, REAL, 'Run to the end');
    await waitRun(p, REAL, 'replay', ['done'], 120000);
    await clickButton(p, REAL, 'Reset');
    await clickButton(p, REAL, '+60 s');
    await settled(p, REAL);
    await clickButton(p, REAL, 'Reset');
    await waitRun(p, REAL, 'replay', ['stopped']);

    // Faults: every worker dies from here on; the real run's file is missing.
    await p.evaluate(() => (window.__breakWorkers = true));
    await poolButton(p).click();
    await untilEvent(p, LAB, 'ekf-fault', null);
    for (const [tag, button] of [
      [NEES, 'Run Monte Carlo'],
      [METER, 'Measure'],
      [WEB, 'Sweep gates'],
      [FIG, 'Compute the table'],
    ]) {
      await clickButton(p, tag, button);
      await untilEvent(p, tag, 'ekf-fault', null);
    }
    await p.$eval(REAL, (e) => (e.src = 'data/none.json'));
    await untilEvent(p, REAL, 'ekf-fault', null);

    for (const d of declarations) {
      const seen = await eventsOf(p, d.tagName);
      const names = new Set(seen.map((e) => e.name));
      const listed = d.events.map((e) => e.name);
      for (const n of names) assert.ok(listed.includes(n), `${d.tagName} dispatched ${n}, which its manifest does not list`);
      for (const n of listed) {
        if (n === 'ekf-run-done' && DONE_ELSEWHERE[d.tagName]) continue;
        assert.ok(names.has(n), `${d.tagName} never dispatched ${n}`);
      }
      for (const e of seen) {
        assert.ok(e.bubbles && e.composed, `${d.tagName} ${e.name} must bubble and be composed`);
        if (e.connected) assert.ok(e.reachedDocument, `${d.tagName} ${e.name} did not reach the document`);
      }
      // Runs are the element's own, and each done one carried its result (kept in its property too).
      const runs = ELEMENTS.find((el) => el.tag === d.tagName).runs.map((r) => r.name);
      for (const e of seen.filter((e) => e.name.startsWith('ekf-run-'))) assert.ok(runs.includes(e.detail.run), `${d.tagName}: run ${e.detail.run}`);
      for (const e of seen.filter((e) => e.name === 'ekf-run-done')) {
        assert.equal(e.detail.result, '[result]');
        assert.ok(e.detail.seconds >= 0);
      }
      for (const e of seen.filter((e) => e.name === 'ekf-run-progress')) assert.ok(e.detail.fraction >= 0 && e.detail.fraction < 1, JSON.stringify(e.detail));
      for (const e of seen.filter((e) => e.name === 'ekf-fault')) assert.ok(e.detail.what && e.detail.todo && e.detail.kind, JSON.stringify(e.detail));
      // Every state change names a state of the one vocabulary, and follows the last one.
      const states = seen.filter((e) => e.name === 'ekf-state-change');
      states.forEach((e, i) => {
        assert.ok(['deferred', 'loading', 'ready', 'running', 'error'].includes(e.detail.state), e.detail.state);
        if (i > 0) assert.equal(e.detail.previous, states[i - 1].detail.state);
      });
    }
    // Each result property holds what its run's last done event carried.
    const results = await p.evaluate(() => [document.querySelector('ekf-loop-lab').seedPoolResult?.pooled.length, document.querySelector('ekf-nees-chart').loopSweepResult?.points.length]);
    assert.ok(results[0] >= 1 && results[1] >= 1, JSON.stringify(results));
    // The lap's readouts are the lab's own numbers at the lap's end.
    const lap = (await eventsOf(p, LAB)).find((e) => e.name === 'ekf-lap');
    assert.equal(lap.detail.lap, 1);
    assert.equal(lap.detail.step, await num(p, LAB, 'data-steps-per-lap'));
    assert.ok(lap.detail.readouts.claimedSigmaM > 0 && lap.detail.readouts.mapRmseM > 0, JSON.stringify(lap.detail));
    await w.context.close();
  });
});
