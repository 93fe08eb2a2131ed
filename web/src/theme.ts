// The widgets' colours at run time. Every colour is a CSS custom property (COLOURS in
// attributes.ts): the shadow styles use them as `var(--_name)` (the page's `--ekf-name`
// when it sets one, else the light or the dark value), and what is drawn on a canvas or by
// uPlot reads the same properties, resolved, through `Theme`.
//
// Light or dark: the element's own `color-scheme` (inherited from the page, or set on the
// element) decides — a page that says `dark` (VitePress's and mdBook's dark themes do)
// gets the dark set, one that says `light` the light set; a page that says nothing, or
// both, follows the reader's system (`prefers-color-scheme`). The element shows its choice
// as `data-theme`, which the styles key on, and redraws when the choice changes: a class
// or style changed on <html> or <body>, or the system's preference changed.
import { COLOURS, SIZES } from './attributes';

export type ThemeName = 'light' | 'dark';
export type ColourName = (typeof COLOURS)[number]['name'];

/** `var(--_name)`, or that colour mixed with transparency (`alpha` < 1), for the styles. */
export function css(name: ColourName, alpha = 1): string {
  return alpha >= 1 ? `var(--_${name})` : `color-mix(in srgb, var(--_${name}) ${Math.round(alpha * 100)}%, transparent)`;
}

/** The custom properties of the light and the dark set: `:host` and `:host([data-theme=dark])`. */
export function paletteCss(): string {
  const set = (which: ThemeName) => COLOURS.map((c) => `--_${c.name}: var(--ekf-${c.name}, ${c[which]});`).join(' ');
  return `:host { ${set('light')} }
:host([data-theme=dark]) { ${set('dark')} }
:host([data-theme=dark]) * { color-scheme: dark; }
:host([data-theme=light]) * { color-scheme: light; }`;
}

/** A colour as [r, g, b, a] (0–255, alpha 0–1), parsed by the canvas: any CSS colour a
 * page may set resolves. */
function rgba(colour: string): [number, number, number, number] {
  const ctx = scratch();
  ctx.fillStyle = '#000';
  ctx.fillStyle = colour;
  const v = String(ctx.fillStyle);
  if (v.startsWith('#')) return [parseInt(v.slice(1, 3), 16), parseInt(v.slice(3, 5), 16), parseInt(v.slice(5, 7), 16), 1];
  const m = v.match(/[\d.]+/g)?.map(Number) ?? [0, 0, 0, 1];
  return [m[0], m[1], m[2], m[3] ?? 1];
}

let scratchCtx: OffscreenCanvasRenderingContext2D | null = null;
const scratch = () => (scratchCtx ??= new OffscreenCanvas(1, 1).getContext('2d')!);

/** The colours an element draws with now, resolved. */
export class Theme {
  private readonly rgb = new Map<string, [number, number, number, number]>();

  constructor(
    readonly name: ThemeName,
    values: (name: ColourName) => string,
  ) {
    for (const c of COLOURS) this.rgb.set(c.name, rgba(values(c.name) || c[name]));
  }

  /** The colour, as canvas and uPlot take it; with `alpha`, that much of it. */
  c(name: ColourName, alpha = 1): string {
    const [r, g, b, a] = this.rgb.get(name)!;
    return `rgba(${r},${g},${b},${a * alpha})`;
  }

  /** Every colour and the set, in one string: two themes draw alike when it is the same. */
  get key(): string {
    return `${this.name}:${[...this.rgb.values()].join(';')}`;
  }

  /** The colour as [r, g, b]. */
  rgbOf(name: ColourName): [number, number, number] {
    const [r, g, b] = this.rgb.get(name)!;
    return [r, g, b];
  }
}

/** The theme of `el` now: light or dark by its `color-scheme`, and its colours as its
 * styles resolve them. */
export function themeOf(el: HTMLElement): Theme {
  const style = getComputedStyle(el);
  const words = style.colorScheme.split(/\s+/);
  const dark = words.includes('dark');
  const light = words.includes('light');
  // On paper the light set, whatever the screen shows: a dark page printed with its
  // backgrounds would be a block of ink (and the widgets print their colours exactly).
  const name: ThemeName = printing() ? 'light' : dark && !light ? 'dark' : light && !dark ? 'light' : prefersDark() ? 'dark' : 'light';
  // The element's data-theme picks the set its properties hold; the values are read
  // under the set chosen.
  if (el.getAttribute('data-theme') !== name) el.setAttribute('data-theme', name);
  const now = getComputedStyle(el);
  return new Theme(name, (n) => now.getPropertyValue(`--_${n}`).trim());
}

const prefersDark = () => typeof matchMedia === 'function' && matchMedia('(prefers-color-scheme: dark)').matches;

/** Whether the page is being printed (between beforeprint and afterprint, or laid out for print). */
let printingNow = false;
const printing = () => printingNow || (typeof matchMedia === 'function' && matchMedia('print').matches);

/** A size the page set (`--ekf-map-height`, `--ekf-chart-height`) in px, or null. */
export function sizeOf(el: Element, which: keyof typeof SIZES): number | null {
  const v = parseFloat(getComputedStyle(el).getPropertyValue(`--_${SIZES[which].name}`));
  return Number.isFinite(v) && v > 0 ? v : null;
}

/** The custom properties of the sizes an element reads (its css()). */
export const sizeCss = (...which: (keyof typeof SIZES)[]): string =>
  `:host { ${which.map((w) => `--_${SIZES[w].name}: var(--ekf-${SIZES[w].name}, none);`).join(' ')} }`;

// ------------------------------------------------------------------ watching

const watchers = new Set<() => void>();
let watching = false;

/** Calls `f` whenever the page's theme may have changed: a class or a style changed on any
 * element (a site's theme switch, a wrapper's, the element's own), a stylesheet added or
 * removed or rewritten in <head>, the system's colour preference, printing. One observer
 * for the page, however many widgets, and at most one round of calls per animation frame
 * (printing calls at once, before the page is laid out for paper). Returns the way to stop. */
export function watchTheme(f: () => void): () => void {
  watchers.add(f);
  if (!watching && typeof MutationObserver === 'function') {
    watching = true;
    const all = () => watchers.forEach((w) => w());
    let pending = false;
    const soon = () => {
      if (pending) return;
      pending = true;
      requestAnimationFrame(() => {
        pending = false;
        all();
      });
    };
    const mo = new MutationObserver(soon);
    mo.observe(document.documentElement, { subtree: true, attributes: true, attributeFilter: ['class', 'style', 'data-theme', 'data-color-scheme', 'media', 'disabled'] });
    // A stylesheet added, removed or rewritten in <head> (a theme's own <style> or <link>).
    mo.observe(document.head ?? document.documentElement, { childList: true, subtree: true, characterData: true });
    matchMedia('(prefers-color-scheme: dark)').addEventListener('change', soon);
    const print = (on: boolean) => () => {
      printingNow = on;
      all();
    };
    addEventListener('beforeprint', print(true));
    addEventListener('afterprint', print(false));
    matchMedia('print').addEventListener('change', all);
  }
  return () => watchers.delete(f);
}
