// What the page says to its readers names nothing they do not have: no "README" (the
// repository's, which a reader of the chapter never sees) and no `cargo` command, in the
// page's own text, any widget's shadow text (option labels and readouts written after a
// run included) or any title or aria-label.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { chapterSession, clickButton, waitRun, waitState, watchedPage } from './harness.mjs';

const DEVELOPER = /README|\bcargo\b/i;
const TAGS = ['ekf-loop-lab', 'ekf-nees-chart', 'ekf-scaling-meter', 'ekf-poisoned-web', 'ekf-real-data', 'ekf-figures'];

let w;
const chapter = chapterSession(async () => {
  w = await watchedPage(chapter.browser, { viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
  await w.page.goto(chapter.url);
  // The real data loads once it nears the view.
  await w.page.locator('ekf-real-data').scrollIntoViewIfNeeded();
  for (const tag of TAGS) await waitState(w.page, tag, ['ready'], 60000);
});

/** Every text a reader can meet, each with where it was found: text nodes outside
 * <style> and <script>, in the document and in every shadow root, and the title,
 * aria-label, placeholder and alt attributes. */
const readerTexts = (page) =>
  page.evaluate(() => {
    const out = [];
    const visit = (root, where) => {
      const walker = document.createTreeWalker(root, NodeFilter.SHOW_ELEMENT | NodeFilter.SHOW_TEXT);
      for (let n = walker.currentNode; n; n = walker.nextNode()) {
        if (n.nodeType === Node.TEXT_NODE) {
          const parent = n.parentElement?.localName;
          if (parent !== 'style' && parent !== 'script' && n.textContent.trim()) out.push([where, n.textContent.trim()]);
          continue;
        }
        for (const a of ['title', 'aria-label', 'placeholder', 'alt']) if (n.hasAttribute?.(a)) out.push([`${where} [${a}]`, n.getAttribute(a)]);
        if (n.shadowRoot) visit(n.shadowRoot, n.localName);
      }
    };
    visit(document.body, 'page');
    return out;
  });

describe('the page speaks to readers', () => {
  test('no README and no cargo in anything a reader sees, before and after the NEES chart has run', async () => {
    const before = await readerTexts(w.page);
    // The check sees what it looks for: the NEES chart's batch choices are there to be read.
    assert.ok(before.some(([where, t]) => where === 'ekf-nees-chart' && /the figure table’s/.test(t)), 'the sweep offers the figure table’s batches');
    await clickButton(w.page, 'ekf-nees-chart', 'Run Monte Carlo');
    await waitRun(w.page, 'ekf-nees-chart', 'monte-carlo', ['done'], 120000);
    const after = await readerTexts(w.page);
    assert.ok(after.some(([, t]) => /every step of the last third/.test(t)), 'the rule the chart states after a run is read');
    const found = [...before, ...after].filter(([, t]) => DEVELOPER.test(t)).map(([where, t]) => `${where}: ${t.slice(0, 120)}`);
    assert.deepEqual(found, []);
    assert.deepEqual(w.problems, []);
  });
});
