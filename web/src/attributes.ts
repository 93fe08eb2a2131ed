// The widgets' definitions, written once: each element's attributes (their names, the
// package config field each one sets, what values it accepts, its default and what it
// does), the properties that mirror them, its runs, its events, its other properties, its
// CSS custom properties and its parts. The elements read and validate their attributes
// and install their properties from these definitions; the README's attribute tables, the
// package's `widgets/*.d.ts`, its `custom-elements.json` and the React and Vue typings
// are generated from them (scripts/element-docs.mjs), and the browser tests walk them.
// Plain data and pure functions only (no DOM): Node imports this file to generate the docs.
//
// Naming: an attribute that sets a field of the package's config is that field's name in
// kebab-case (`clutterRate` ↔ `clutter-rate`, `straightLengthM` ↔ `straight-length-m`);
// an attribute with no `field` is the widget's own (how it plays, what it shows). Older
// names stay as documented aliases (`loop-length`, `clutter`); the canonical name wins
// when both are given. Every attribute, alias included, is also a property of the same
// name in camelCase (`straight-length-m` ↔ `straightLengthM`).

/** What an attribute's text may be. */
export type AttributeType =
  /** A finite number in [min, max] (an integer when `integer`). */
  | { kind: 'number'; min: number; max: number; integer?: boolean; unit?: string }
  /** One of a few numbers (a slider's stops). */
  | { kind: 'stops'; values: readonly number[]; unit?: string }
  /** One of a few words. */
  | { kind: 'choice'; values: readonly string[] }
  /** A boolean: present (empty, "true" or its own name) or absent ("false" also means off). */
  | { kind: 'flag' }
  /** A URL, relative to the page. */
  | { kind: 'url' };

export type AttributeValue = number | string | boolean;

export interface AttributeDef {
  /** The canonical name: the kebab-case of `field` when there is one. */
  name: string;
  /** The field of the package's config (of the element's `api` class) this attribute sets. */
  field?: string;
  /** Older names read as this one. */
  aliases?: readonly string[];
  type: AttributeType;
  /** The value when the attribute is absent or invalid; for a `url`, an empty string
   * means "the widget's own default", described by `defaultText`; `null` means the
   * package's own default, which the widget asks the package for (`defaultText` says
   * which). */
  default: AttributeValue | null;
  /** How the default is written in the docs when it is not the literal value. */
  defaultText?: string;
  /** What the attribute does, including what changing it after load does. */
  description: string;
}

/** A long computation of an element (a background worker's job, or the real-data
 * replay): announced by the `ekf-run-*` events with `detail.run` its name, its last
 * result kept in the property `<name>Result`, its state and progress in the attributes
 * `data-<attribute>-state` and `data-<attribute>-progress`. */
export interface RunDef {
  name: string;
  /** The middle of its `data-*-state` and `data-*-progress` attributes. */
  attribute: string;
  /** What it computes, and how a reader starts it. */
  description: string;
}

/** A read-only property beyond the attributes' (results, the config, the current frame). */
export interface PropertyDef {
  name: string;
  /** Its TypeScript type, in the package's `widgets/api-types.d.ts` names. */
  type: string;
  description: string;
}

/** A CSS custom property the element reads: set it on the element (or an ancestor). */
export interface CssPropertyDef {
  name: string;
  /** Its value when the page sets none (the light theme's). */
  default: string;
  description: string;
}

/** A shadow part a page can style with `ekf-…::part(name)`. */
export interface PartDef {
  name: string;
  description: string;
}

export interface ElementDef {
  tag: string;
  /** The widget's name in the chapter. */
  title: string;
  /** The package class whose config the attributes' `field`s belong to. */
  api: string;
  attributes: readonly AttributeDef[];
  /** Its runs, in the order of the widget. */
  runs: readonly RunDef[];
  /** The type of its runs' results, by run name (in `widgets/api-types.d.ts`). */
  runsType: string;
  /** The type of its lap readouts when it plays laps (it then dispatches `ekf-lap`). */
  lapType?: string;
  /** The type of its `config` property: the settings it runs with now. */
  configType: string;
  /** Read-only properties besides `state`, `config` and the runs' results. */
  properties: readonly PropertyDef[];
  cssProperties: readonly CssPropertyDef[];
  parts: readonly PartDef[];
}

// ------------------------------------------------------------------ theme

/** A colour of the widgets: set `--ekf-<name>` on the element or an ancestor (the site's
 * own theme rules, say) to change it; unset, the widget uses its light or its dark value
 * (the dark ones where the page's `color-scheme` is dark, or, on a page that declares
 * none, where the reader's system prefers dark). */
export interface ColourDef {
  name: string;
  light: string;
  dark: string;
  /** What it paints: a background, text (≥ 4.5:1 against `on`), or a graphic — a line,
   * an ellipse, a mark, a heatmap end (≥ 3:1 against `on`). */
  kind: 'surface' | 'text' | 'graphic';
  /** The colour it is drawn on. */
  on?: string;
  description: string;
}

export const COLOURS: readonly ColourDef[] = [
  { name: 'bg', light: '#ffffff', dark: '#1c1c24', kind: 'surface', description: 'the widget’s background' },
  { name: 'surface', light: '#fbfbfd', dark: '#15151c', kind: 'surface', description: 'the background of maps, charts and the event log' },
  { name: 'border', light: '#d8d8e0', dark: '#44445a', kind: 'surface', description: 'the widget’s frame' },
  { name: 'rule', light: '#e3e3ea', dark: '#33333f', kind: 'surface', description: 'separators, table rules and chart grids' },
  { name: 'control-bg', light: '#f4f4f8', dark: '#2c2c38', kind: 'surface', description: 'buttons' },
  { name: 'control-hover', light: '#e9e9f2', dark: '#383848', kind: 'surface', description: 'a button under the pointer' },
  { name: 'tint', light: '#f3eefa', dark: '#2d2440', kind: 'surface', description: 'a highlighted row or box (a rule, the map shown, a pressed preset)' },
  { name: 'heat-mid', light: '#f7f7f7', dark: '#26262f', kind: 'surface', description: 'the correlation heatmap at 0' },
  { name: 'fg', light: '#1d1d28', dark: '#e9e9f1', kind: 'text', description: 'text' },
  { name: 'muted', light: '#5f5f70', dark: '#a8a8ba', kind: 'text', description: 'notes, legends and axis labels' },
  { name: 'control-fg', light: '#1d1d28', dark: '#e9e9f1', kind: 'text', on: 'control-bg', description: 'a button’s text' },
  { name: 'control-border', light: '#7d7d90', dark: '#7a7a92', kind: 'graphic', on: 'bg', description: 'the outline of buttons and fields' },
  { name: 'focus', light: '#7b3fb3', dark: '#c49bf0', kind: 'graphic', on: 'bg', description: 'the keyboard focus ring' },
  { name: 'warn', light: '#b8321f', dark: '#ff8a7a', kind: 'text', description: 'faults and refused values; duplicates and robot-born landmarks' },
  { name: 'warn-bg', light: '#fff7e6', dark: '#3a2a12', kind: 'surface', description: 'the box of a refused attribute' },
  { name: 'warn-fg', light: '#5c3900', dark: '#ffd8a3', kind: 'text', on: 'warn-bg', description: 'the text in that box' },
  { name: 'alert-bg', light: '#fdf0ee', dark: '#3a1c1a', kind: 'surface', description: 'the box of a sweep that failed' },
  { name: 'ok', light: '#1a7f37', dark: '#56d364', kind: 'text', description: 'a row of the figure table that passes' },
  { name: 'tag-bg', light: '#fff1d6', dark: '#3d2c0a', kind: 'surface', description: 'a small label (quick)' },
  { name: 'tag-fg', light: '#7a4a00', dark: '#ffd28a', kind: 'text', on: 'tag-bg', description: 'its text' },
  { name: 'truth', light: '#222222', dark: '#e6e6ee', kind: 'graphic', on: 'surface', description: 'the true robot, beacons and path' },
  { name: 'est', light: '#7b3fb3', dark: '#b48be8', kind: 'graphic', on: 'surface', description: 'the estimate: the filter’s pose, landmarks, ellipses and its curves' },
  { name: 'corr', light: '#e66101', dark: '#ff9a52', kind: 'graphic', on: 'surface', description: 'what was measured this step, the diagonal-only filter, positive correlation, dead reckoning' },
  { name: 'anti', light: '#2166ac', dark: '#6cb0ff', kind: 'graphic', on: 'surface', description: 'negative correlation, wrong associations, the right-invariant EKF' },
  { name: 'cand', light: '#1a7a6e', dark: '#4fd6c4', kind: 'graphic', on: 'surface', description: 'candidates on the provisional list, beacons left unmapped, the first-estimates filter' },
  { name: 'false-mark', light: '#c2007f', dark: '#ff6ad5', kind: 'graphic', on: 'surface', description: 'false landmarks (born from clutter)' },
  { name: 'half', light: '#8c510a', dark: '#dba45c', kind: 'graphic', on: 'surface', description: 'the NEES band of half the width' },
  { name: 'line', light: '#555566', dark: '#aeb0c4', kind: 'graphic', on: 'surface', description: 'reference lines (y = x, a band’s edges) and labels drawn on a chart' },
  { name: 'line-soft', light: '#80809a', dark: '#80829a', kind: 'graphic', on: 'surface', description: 'secondary reference lines (a lap’s end, y = 10x)' },
];

/** Sizes a page can set, as CSS lengths in px, on the element or an ancestor. */
export const SIZES = {
  map: { name: 'map-height', description: 'the height of the map (px); unset, it follows the world’s shape (160–420 px, the real run’s 200–520 px)' },
  chart: { name: 'chart-height', description: 'the height of each chart (px); unset, each chart’s own (170–280 px)' },
} as const;

const colours: CssPropertyDef[] = COLOURS.map((c) => ({
  name: `--ekf-${c.name}`,
  default: c.light,
  description: `${c.description[0].toUpperCase()}${c.description.slice(1)} (dark: ${c.dark}).`,
}));
const size = (s: (typeof SIZES)[keyof typeof SIZES]): CssPropertyDef => ({ name: `--ekf-${s.name}`, default: 'unset', description: `${s.description[0].toUpperCase()}${s.description.slice(1)}.` });

/** The parts every widget has: ekf-…::part(name). */
const frameParts: PartDef[] = [
  { name: 'frame', description: 'the widget’s box: its border, padding and background' },
  { name: 'title', description: 'its heading' },
  { name: 'controls', description: 'each row of controls, left out when printed' },
];
const part = (name: string, description: string): PartDef => ({ name, description });
const READOUTS = part('readouts', 'a row of readouts: the numbers the widget reports');
const LEGEND = part('legend', 'a legend under a drawing');
const CHART = part('chart', 'a chart, in its box');
const MAP = part('map', 'a drawing on canvas: the map, the heatmap');

const SEED_MAX = 4294967295;

const seed = (what: string): AttributeDef => ({
  name: 'seed',
  field: 'seed',
  type: { kind: 'number', min: 0, max: SEED_MAX, integer: true },
  default: 1,
  description: what,
});

const straightLength = (max: number, integer: boolean, what: string): AttributeDef => ({
  name: 'straight-length-m',
  field: 'straightLengthM',
  aliases: ['loop-length'],
  type: { kind: 'number', min: 2, max, integer, unit: 'm' },
  default: 14,
  description: what,
});

/** Playback speed in multiples of real time: the slider's stops. */
export const LAP_SPEEDS: readonly number[] = [1, 2, 5, 10, 20, 50];
export const REPLAY_SPEEDS: readonly number[] = [1, 2, 5, 10, 20, 30, 50, 100, 200];

const speed = (values: readonly number[], dflt: number): AttributeDef => ({
  name: 'speed',
  type: { kind: 'stops', values, unit: '× real time' },
  default: dflt,
  description: 'Playback speed in multiples of real time; sets the Speed slider.',
});

const laps = (dflt: number): AttributeDef => ({
  name: 'laps',
  type: { kind: 'number', min: 1, max: 20 },
  default: dflt,
  description: 'Laps after which play stops; a run already past it stops where it is.',
});

const autoplay: AttributeDef = {
  name: 'autoplay',
  type: { kind: 'flag' },
  default: false,
  description: 'Play on load (never under `prefers-reduced-motion`); added later it starts play, removed it pauses.',
};

/** The most background workers a long run uses, whatever the reader's machine. */
export const MAX_WORKERS = 8;

/** The cap on a long run's pool of workers (every run of the element but a measurement). */
const workers: AttributeDef = {
  name: 'workers',
  type: { kind: 'number', min: 1, max: MAX_WORKERS, integer: true },
  default: MAX_WORKERS,
  defaultText: `one per logical core of the reader’s machine (\`navigator.hardwareConcurrency\`), at most ${MAX_WORKERS} and at most the run’s cells`,
  description:
    'The most background workers a long run starts: its independent runs are shared among them, and the result is the same bit for bit on any number; the run’s status says how many it used. A change applies to the next run.',
};

const autorun = (what: string): AttributeDef => ({
  name: 'autorun',
  type: { kind: 'flag' },
  default: false,
  description: `${what} on load (never under \`prefers-reduced-motion\`); added later it starts one.`,
});

export const LOOP_LAB: ElementDef = {
  tag: 'ekf-loop-lab',
  title: 'w14.1 loop lab',
  api: 'LoopLab',
  attributes: [
    {
      ...seed('Seed of the world’s noise; a change restarts the lab.'),
      // The package searches for the seed whose one lap shows exercise 4's lesson plainly.
      default: null,
      defaultText: 'the package’s `defaultLoopSeed()`',
    },
    straightLength(60, false, 'Length of each of the lap’s two straights; a change restarts the lab.'),
    laps(2),
    speed(LAP_SPEEDS, 10),
    {
      name: 'diagonal-only',
      field: 'diagonalOnly',
      type: { kind: 'flag' },
      default: false,
      description: 'The ablation: cut every off-diagonal block of Σ after every update; a change replays the same world to the current step.',
    },
    autoplay,
    workers,
  ],
  runs: [
    {
      name: 'seedPool',
      attribute: 'pool',
      description: 'Exercise 4 over seeds: the lap honest and diagonal-only for the package’s seed pool (the Pool seeds button).',
    },
  ],
  runsType: 'LoopLabRuns',
  lapType: 'LoopLapReadouts',
  configType: 'LoopLabSettings',
  properties: [{ name: 'step', type: 'number', description: 'The step of the frame on screen (0 before the first).' }],
  cssProperties: [...colours, size(SIZES.map), size(SIZES.chart)],
  parts: [...frameParts, MAP, LEGEND, READOUTS, CHART],
};

export const NEES_CHART: ElementDef = {
  tag: 'ekf-nees-chart',
  title: 'w14.2 NEES chart',
  api: 'NeesLab',
  attributes: [
    straightLength(40, true, 'Loop length of the Monte Carlo; sets the slider, and reruns a Monte Carlo already drawn.'),
    {
      name: 'runs',
      field: 'runs',
      type: { kind: 'number', min: 1, max: 400, integer: true },
      default: 40,
      description: 'M, the Monte-Carlo runs; reruns a Monte Carlo already drawn.',
    },
    seed('Seed the runs’ seeds derive from; reruns a Monte Carlo already drawn.'),
    {
      name: 'mode',
      type: { kind: 'choice', values: ['mean', 'single'] },
      default: 'mean',
      description: 'What the chart shows: the mean over the runs, or a single run against both bands.',
    },
    {
      name: 'compare',
      type: { kind: 'flag' },
      default: false,
      description: 'Also drive the same runs with first-estimates Jacobians and the right-invariant EKF, on one chart; reruns a Monte Carlo already drawn.',
    },
    autorun('Run a Monte Carlo'),
    workers,
  ],
  runs: [
    { name: 'monteCarlo', attribute: 'monte-carlo', description: 'The Monte Carlo of M runs at the loop length (Run Monte Carlo, or a changed setting once one is drawn).' },
    { name: 'loopSweep', attribute: 'sweep', description: 'Exercise 5’s sweep: batches of M runs at every loop length (Sweep loop lengths).' },
  ],
  runsType: 'NeesChartRuns',
  configType: 'NeesChartSettings',
  properties: [],
  cssProperties: [...colours, size(SIZES.chart)],
  parts: [...frameParts, CHART, LEGEND, READOUTS],
};

export const SCALING_METER: ElementDef = {
  tag: 'ekf-scaling-meter',
  title: 'w14.3 scaling meter',
  api: 'ScalingMeter',
  attributes: [
    {
      name: 'max-ms',
      type: { kind: 'number', min: 1, max: 2000, unit: 'ms' },
      default: 100,
      description: 'Stop once one update takes this long; a measurement running restarts.',
    },
    {
      name: 'max-mb',
      type: { kind: 'number', min: 1, max: 2048, unit: 'MB' },
      default: 512,
      description: 'Stop before a dense Σ would pass this size; a measurement running restarts.',
    },
    {
      name: 'max-n',
      type: { kind: 'number', min: 10, max: 1000000, integer: true },
      default: 100000,
      description: 'The largest N to measure (the package’s `ScalingMeter.maxLandmarks` caps it); a measurement running restarts.',
    },
    seed('Seed of the filters built for timing; a measurement running restarts.'),
    autorun('Measure'),
  ],
  runs: [{ name: 'scaling', attribute: 'measurement', description: 'Times observation updates for growing N until a limit (Measure).' }],
  runsType: 'ScalingMeterRuns',
  configType: 'ScalingMeterSettings',
  properties: [],
  cssProperties: [...colours, size(SIZES.chart)],
  parts: [...frameParts, CHART, LEGEND, READOUTS],
};

export const POISONED_WEB: ElementDef = {
  tag: 'ekf-poisoned-web',
  title: 'w14.4 poisoned web',
  api: 'PoisonedWeb',
  attributes: [
    seed('Seed of the world’s noise and clutter; a change replays to the current step.'),
    straightLength(60, false, 'Length of each of the lap’s two straights; a change replays to the current step.'),
    {
      name: 'clutter-rate',
      field: 'clutterRate',
      aliases: ['clutter'],
      type: { kind: 'number', min: 0, max: 3, unit: 'per step' },
      default: 0.5,
      description: 'Expected false detections per frame (Poisson); sets the slider and replays to the current step.',
    },
    {
      name: 'gate',
      field: 'gate',
      type: { kind: 'number', min: 1, max: 25 },
      // The chapter's γ_gate, which the package states (its PoisonedWeb's default).
      default: null,
      defaultText: 'the chapter’s γ_gate, the package’s `runDefaults().chapterGate`',
      description: 'γ_gate as a χ²(2) value; sets the slider and replays to the current step.',
    },
    {
      name: 'provisional',
      field: 'provisional',
      type: { kind: 'flag' },
      default: true,
      description: 'Hold new features on the provisional list before birth (`provisional="false"` turns it off); replays to the current step.',
    },
    {
      name: 'association',
      field: 'association',
      type: { kind: 'choice', values: ['individual', 'jcbb'] },
      default: 'individual',
      description: 'Which association the map shows: the chapter’s individual maximum likelihood or joint compatibility (JCBB); the counters show both, run on the same world. Sets the select and replays to the current step.',
    },
    laps(3),
    speed(LAP_SPEEDS, 10),
    autoplay,
    workers,
  ],
  runs: [
    { name: 'gateSweep', attribute: 'gate-sweep', description: 'Exercise 6’s sweep: duplicates and wrong associations against the gate, both associations (Sweep gates).' },
    { name: 'clutterSweep', attribute: 'clutter-sweep', description: 'Exercise 7’s sweep: false landmarks against the clutter rate, with and without the provisional list (Sweep clutter).' },
  ],
  runsType: 'PoisonedWebRuns',
  lapType: 'PoisonedCounters',
  configType: 'PoisonedWebSettings',
  properties: [{ name: 'step', type: 'number', description: 'The step of the frame on screen (0 before the first).' }],
  cssProperties: [...colours, size(SIZES.map), size(SIZES.chart)],
  parts: [...frameParts, MAP, LEGEND, READOUTS, CHART],
};

export const REAL_DATA: ElementDef = {
  tag: 'ekf-real-data',
  title: 'UTIAS real-data run',
  api: 'UtiasReplay',
  attributes: [
    {
      name: 'mode',
      field: 'mode',
      type: { kind: 'choice', values: ['known', 'unknown'] },
      default: 'known',
      description: 'Correspondences: barcodes name the landmarks, or they are hidden and the other robots stay in as clutter; a change restarts the replay.',
    },
    speed(REPLAY_SPEEDS, 30),
    {
      name: 'src',
      type: { kind: 'url' },
      default: '',
      defaultText: '`data/utias-compact.json` beside the module',
      description: 'The compact export to replay, fetched when the widget comes near the viewport; a change loads the new one.',
    },
    autoplay,
  ],
  runs: [
    {
      name: 'replay',
      attribute: 'replay',
      description: 'The recorded run replayed to its end (by playing, jumping or Run to the end); its result is the scores over the whole run.',
    },
  ],
  runsType: 'RealDataRuns',
  configType: 'RealDataSettings',
  properties: [{ name: 'time', type: 'number', description: 'Seconds of the recorded run replayed so far.' }],
  cssProperties: [...colours, size(SIZES.map)],
  parts: [...frameParts, MAP, LEGEND, READOUTS],
};

export const FIGURES: ElementDef = {
  tag: 'ekf-figures',
  title: 'figure table (F1–F7), computed in the browser',
  api: 'FigureTable',
  attributes: [
    {
      name: 'quick',
      field: 'quick',
      type: { kind: 'flag' },
      default: false,
      description: 'The smaller Monte Carlo (fewer batches and seeds): its rows say they are quick and are not the full table’s numbers; sets the Quick checkbox, and restarts a table being computed.',
    },
    autorun('Compute the table'),
    workers,
  ],
  runs: [{ name: 'figures', attribute: 'figures', description: 'Every figure’s Monte Carlo and the table’s rows (Compute the table).' }],
  runsType: 'FiguresRuns',
  configType: 'FiguresSettings',
  properties: [],
  cssProperties: colours,
  parts: frameParts,
};

/** Every element, in the order of the page. */
export const ELEMENTS: readonly ElementDef[] = [LOOP_LAB, NEES_CHART, SCALING_METER, POISONED_WEB, REAL_DATA, FIGURES];

/** The [min, max] of numeric attribute `name` of `el`: a slider's range. */
export function rangeOf(el: ElementDef, name: string): { min: number; max: number } {
  const t = definitionOf(el, name)?.type;
  if (t?.kind !== 'number') throw new Error(`${el.tag} ${name} is not a number attribute`);
  return { min: t.min, max: t.max };
}

/** The values of `stops` attribute `name` of `el`: a stepped slider's stops. */
export function stopsOf(el: ElementDef, name: string): readonly number[] {
  const t = definitionOf(el, name)?.type;
  if (t?.kind !== 'stops') throw new Error(`${el.tag} ${name} is not a stops attribute`);
  return t.values;
}

/** camelCase → kebab-case: `straightLengthM` → `straight-length-m`. */
export const kebab = (field: string): string => field.replace(/[A-Z]/g, (c) => `-${c.toLowerCase()}`);

/** Every attribute name an element observes: the canonical names and their aliases. */
export const observedNames = (el: ElementDef): string[] => el.attributes.flatMap((a) => [a.name, ...(a.aliases ?? [])]);

/** The definition `name` (canonical or alias) belongs to. */
export const definitionOf = (el: ElementDef, name: string): AttributeDef | undefined =>
  el.attributes.find((a) => a.name === name || a.aliases?.includes(name));

/** The accepted values, in words: "a number in [0, 3] (per step)". */
export function accepted(def: AttributeDef): string {
  const t = def.type;
  switch (t.kind) {
    case 'number': {
      const unit = t.unit ? ` (${t.unit})` : '';
      return `${t.integer ? 'an integer' : 'a number'} in [${t.min}, ${t.max}]${unit}`;
    }
    case 'stops':
      return `one of ${t.values.join(', ')}${t.unit ? ` (${t.unit})` : ''}`;
    case 'choice':
      return `one of ${t.values.map((v) => `"${v}"`).join(', ')}`;
    case 'flag':
      return `a flag: present (empty or "true") or absent (or "false")`;
    case 'url':
      return 'a URL';
  }
}

/** The default, as the docs and the warnings write it. */
export const defaultText = (def: AttributeDef): string =>
  def.defaultText ?? (typeof def.default === 'string' ? `"${def.default}"` : String(def.default));

export interface Parsed {
  /** null: the package's default (a definition whose `default` is null). */
  value: AttributeValue | null;
  /** Why `raw` was refused (the value is then the default). */
  warning?: string;
}

/** Reads an attribute's text (null: absent) as its definition says. An absent attribute
 * is its default; an invalid one is its default too, with a warning that names the
 * attribute, what it accepts and the default used. Never clamps or rounds. */
export function parse(def: AttributeDef, raw: string | null, given = def.name): Parsed {
  if (raw === null) return { value: def.default };
  const t = def.type;
  const refuse = (): Parsed => ({
    value: def.default,
    warning: `${given}="${raw}" is not accepted: ${given} takes ${accepted(def)}. Using the default, ${defaultText(def)}.`,
  });
  const text = raw.trim();
  switch (t.kind) {
    case 'number': {
      const v = text === '' ? NaN : Number(text);
      if (!Number.isFinite(v) || v < t.min || v > t.max || (t.integer && !Number.isInteger(v))) return refuse();
      return { value: v };
    }
    case 'stops': {
      const v = text === '' ? NaN : Number(text);
      return t.values.includes(v) ? { value: v } : refuse();
    }
    case 'choice':
      return t.values.includes(text) ? { value: text } : refuse();
    case 'flag':
      if (text === '' || text === 'true' || text === def.name || text === given) return { value: true };
      if (text === 'false') return { value: false };
      return refuse();
    case 'url':
      return text === '' ? refuse() : { value: text };
  }
}

// ------------------------------------------------------------------ properties and events

/** kebab-case → camelCase: `straight-length-m` → `straightLengthM`; an attribute's property. */
export const camel = (name: string): string => name.replace(/-([a-z])/g, (_, c: string) => c.toUpperCase());

/** Every attribute name with its property name, canonical names and aliases alike. */
export const attributeProperties = (el: ElementDef): { attribute: string; property: string; def: AttributeDef }[] =>
  el.attributes.flatMap((def) => [def.name, ...(def.aliases ?? [])].map((attribute) => ({ attribute, property: camel(attribute), def })));

/** The TypeScript type of an attribute's property (what its getter returns). */
export function propertyType(def: AttributeDef): string {
  const t = def.type;
  const base =
    t.kind === 'number' || t.kind === 'stops'
      ? 'number'
      : t.kind === 'choice'
        ? t.values.map((v) => `'${v}'`).join(' | ')
        : t.kind === 'flag'
          ? 'boolean'
          : 'string';
  // A default the package gives is known once the package is loaded: null before.
  return def.default === null ? `${base} | null` : base;
}

/** The property holding the last result of run `run`. */
export const resultProperty = (run: RunDef): string => `${run.name}Result`;

/** One kind of event the elements dispatch: bubbling and composed, so a listener on the
 * element or any ancestor (the document too) hears it. */
export interface EventDef {
  name: string;
  /** Its `detail` type for element `el` (in `widgets/api-types.d.ts` names). */
  detail(el: ElementDef): string;
  description: string;
  /** Whether element `el` dispatches it. */
  appliesTo(el: ElementDef): boolean;
}

const always = () => true;
const hasRuns = (el: ElementDef) => el.runs.length > 0;

export const EVENTS: readonly EventDef[] = [
  {
    name: 'ekf-state-change',
    detail: () => 'StateChangeDetail',
    description: 'The element’s `state` changed (`detail.state`, `detail.previous`).',
    appliesTo: always,
  },
  {
    name: 'ekf-run-start',
    detail: (el) => `RunStartDetail<keyof ${el.runsType}>`,
    description: 'A run began (`detail.run` names it).',
    appliesTo: hasRuns,
  },
  {
    name: 'ekf-run-progress',
    detail: (el) => `RunProgressDetail<keyof ${el.runsType}>`,
    description: 'How far the run is (`detail.fraction`, in [0, 1)), a few times a second at most.',
    appliesTo: hasRuns,
  },
  {
    name: 'ekf-run-done',
    detail: (el) => `RunDoneDetail<${el.runsType}>`,
    description: 'The run finished: `detail.result` (also in the run’s `…Result` property) and `detail.seconds`, its wall time; for a run on a pool of workers `detail.pool` too: the workers it used (also in `data-<run>-workers`) and where its time went.',
    appliesTo: hasRuns,
  },
  {
    name: 'ekf-run-stop',
    detail: (el) => `RunStopDetail<keyof ${el.runsType}>`,
    description: 'The run ended before it finished: stopped, replaced by a new run, or the element left the page (`detail.reason`).',
    appliesTo: hasRuns,
  },
  {
    name: 'ekf-lap',
    detail: (el) => `LapDetail<${el.lapType}>`,
    description: 'Play crossed the end of a lap (`detail.lap`, `detail.step`, `detail.readouts`); a replay to a step says nothing.',
    appliesTo: (el) => el.lapType !== undefined,
  },
  {
    name: 'ekf-fault',
    detail: () => 'FaultDetail',
    description: 'The widget shows a fault, in the words shown (`detail.what`, `detail.todo`, `detail.detail`; `detail.run` when only that run’s section shows it).',
    appliesTo: always,
  },
];

/** The words of an element's `state` (its `data-state` attribute), the same for every element. */
export const STATES = [
  { name: 'deferred', description: 'waiting to come near the viewport before it loads anything (`<ekf-real-data>`)' },
  { name: 'loading', description: 'fetching what it needs (the wasm module, the recorded run)' },
  { name: 'ready', description: 'loaded, nothing under way' },
  { name: 'running', description: 'a run under way, or playing' },
  { name: 'error', description: 'a fault is shown over the widget (its `ekf-fault` event said which)' },
] as const;

/** The words of a run's `data-<run>-state`. */
export const RUN_STATES = [
  { name: 'idle', description: 'not run yet' },
  { name: 'running', description: 'under way (`data-<run>-progress` says how far)' },
  { name: 'done', description: 'finished (`data-<run>-seconds` says how long it took)' },
  { name: 'stopped', description: 'ended before it finished' },
  { name: 'error', description: 'failed (the fault is shown)' },
] as const;

/** The events element `el` dispatches. */
export const eventsOf = (el: ElementDef): EventDef[] => EVENTS.filter((e) => e.appliesTo(el));
