// The widgets' attributes, defined once: their names, the package config field each one
// sets, what values it accepts, its default and what it does. The elements read and
// validate their attributes from these definitions, the README's attribute table and the
// package's `widgets/*.d.ts` are generated from them (scripts/readme-attributes.mjs), and
// the browser tests walk them. Plain data and pure functions only (no DOM): Node imports
// this file to generate the docs.
//
// Naming: an attribute that sets a field of the package's config is that field's name in
// kebab-case (`clutterRate` ↔ `clutter-rate`, `straightLengthM` ↔ `straight-length-m`);
// an attribute with no `field` is the widget's own (how it plays, what it shows). Older
// names stay as documented aliases (`loop-length`, `clutter`); the canonical name wins
// when both are given.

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

export interface ElementDef {
  tag: string;
  /** The widget's name in the chapter. */
  title: string;
  /** The package class whose config the attributes' `field`s belong to. */
  api: string;
  attributes: readonly AttributeDef[];
}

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
  ],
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
  ],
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
  ],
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
  ],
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
