// What the package says about its custom elements, generated from their definitions
// (web/src/attributes.ts) and their public types (web/src/api-types.ts):
//
//   manifest(defs)        custom-elements.json (the Custom Elements Manifest, schema 2.1.0)
//   declarations(defs)    widgets/index.d.ts: each element's class, properties and events
//   apiTypes()            widgets/api-types.d.ts: the types the properties and events carry
//   jsxTypes(manifest)    widgets/jsx.d.ts: the elements in React 19's JSX
//   vueTypes(manifest)    widgets/vue.d.ts: the elements as Vue's GlobalComponents
//
// web/vite.widgets.config.ts writes them into pkg/ when it builds the widgets; the browser
// tests compare the manifest with the elements themselves.
import { readFileSync } from 'node:fs';
import ts from 'typescript';

/** The element's module in the package: `ekf-loop-lab` → `loop-lab`. */
export const moduleName = (el) => el.tag.replace(/^ekf-/, '');
/** Its class: `ekf-loop-lab` → `EkfLoopLab`. */
export const className = (el) => el.tag.replace(/(^|-)([a-z])/g, (_, __, c) => c.toUpperCase());

const attributeDoc = (defs, a) =>
  `${a.description} Accepts ${defs.accepted(a)}; default ${defs.defaultText(a)}.`;

/** The Custom Elements Manifest of every element. */
export function manifest(defs) {
  const { ELEMENTS, attributeProperties, propertyType, resultProperty, eventsOf, defaultText } = defs;
  return {
    schemaVersion: '2.1.0',
    readme: 'README.md',
    modules: ELEMENTS.map((el) => {
      const path = `widgets/${moduleName(el)}.js`;
      const name = className(el);
      const attributes = attributeProperties(el).map(({ attribute, property, def }) => ({
        name: attribute,
        fieldName: property,
        type: { text: propertyType(def) },
        default: defaultText(def),
        description: attribute === def.name ? attributeDoc(defs, def) : `Alias of \`${def.name}\` (the canonical name wins when both are given).`,
      }));
      const members = [
        ...attributeProperties(el).map(({ attribute, property, def }) => ({
          kind: 'field',
          name: property,
          type: { text: propertyType(def) },
          default: defaultText(def),
          attribute,
          reflects: true,
          description:
            attribute === def.name
              ? `The \`${attribute}\` attribute as a property (reads the value in use, writes the attribute). ${attributeDoc(defs, def)}`
              : `The alias \`${attribute}\` as a property: reads \`${def.name}\`'s value, writes \`${def.name}\`.`,
        })),
        {
          kind: 'field',
          name: 'state',
          type: { text: 'WidgetState' },
          readonly: true,
          description: 'The element’s state: `deferred`, `loading`, `ready`, `running` or `error` (its `data-state` attribute too).',
        },
        {
          kind: 'field',
          name: 'config',
          type: { text: el.configType },
          readonly: true,
          description: 'The settings the element runs with now, as the package’s config takes them.',
        },
        ...el.runs.map((r) => ({
          kind: 'field',
          name: resultProperty(r),
          type: { text: `${el.runsType}['${r.name}'] | null` },
          readonly: true,
          description: `The last result of the run \`${r.name}\` (null before the first finishes): ${r.description}`,
        })),
        ...el.properties.map((p) => ({ kind: 'field', name: p.name, type: { text: p.type }, readonly: true, description: p.description })),
      ];
      const events = eventsOf(el).map((e) => ({ name: e.name, type: { text: `CustomEvent<${e.detail(el)}>` }, description: e.description }));
      return {
        kind: 'javascript-module',
        path,
        declarations: [
          {
            kind: 'class',
            name,
            tagName: el.tag,
            customElement: true,
            description: `The chapter’s ${el.title}; its attributes set fields of the package’s \`${el.api}\`. Runs: ${
              el.runs.map((r) => `\`${r.name}\` (\`data-${r.attribute}-state\`)`).join(', ') || 'none'
            }.`,
            superclass: { name: 'HTMLElement', package: 'global:' },
            attributes,
            members,
            events,
            cssProperties: el.cssProperties.map((c) => ({ name: c.name, default: c.default, description: c.description })),
            cssParts: el.parts.map((p) => ({ name: p.name, description: p.description })),
          },
        ],
        exports: [
          { kind: 'js', name, declaration: { name, module: path } },
          { kind: 'custom-element-definition', name: el.tag, declaration: { name, module: path } },
        ],
      };
    }),
  };
}

const doc = (text, indent = '') => `${indent}/** ${text.replaceAll('*/', '*\\/')} */`;

/** The manifest's element declarations, in order. */
const declarationsOf = (m) => m.modules.map((mod) => mod.declarations[0]);

/** The names a type text uses from api-types (capitalized identifiers). */
const API_IMPORTS = (texts) => [...new Set(texts.flatMap((t) => t.match(/\b[A-Z][A-Za-z]+\b/g) ?? []))];

/** widgets/index.d.ts: every element's class with its properties and typed events. */
export function declarations(defs) {
  const m = manifest(defs);
  const decls = declarationsOf(m);
  const eventMap = (d) => `${d.name}EventMap`;
  const texts = decls.flatMap((d) => [...d.members.map((x) => x.type.text), ...d.events.map((e) => e.type.text)]);
  const globalNames = new Set(['HTMLElement', 'CustomEvent', 'Extract']);
  const imports = API_IMPORTS(texts).filter((n) => !globalNames.has(n)).sort();
  const cls = (d) => {
    const fields = d.members.map((x) => `${doc(x.description, '  ')}\n  ${x.readonly ? 'readonly ' : ''}${x.name}: ${x.type.text};`);
    return `${doc(d.description)}
export interface ${eventMap(d)} extends HTMLElementEventMap {
${d.events.map((e) => `${doc(e.description, '  ')}\n  '${e.name}': ${e.type.text};`).join('\n')}
}

${doc(`\`<${d.tagName}>\`. ${d.description}`)}
export declare class ${d.name} extends HTMLElement {
  readonly tagName: '${d.tagName.toUpperCase()}';
${fields.join('\n')}
  addEventListener<K extends keyof ${eventMap(d)}>(type: K, listener: (this: ${d.name}, ev: ${eventMap(d)}[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof ${eventMap(d)}>(type: K, listener: (this: ${d.name}, ev: ${eventMap(d)}[K]) => unknown, options?: boolean | EventListenerOptions): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}`;
  };
  return `// Generated from web/src/attributes.ts by scripts/element-docs.mjs; do not edit.
// Importing this module defines every element.
import type { ${imports.join(', ')} } from './api-types.js';

export type * from './api-types.js';

${decls.map(cls).join('\n\n')}

/** Instantiates the package's wasm module, once per page; every widget awaits it. */
export declare function initWasm(): Promise<typeof import('../ekf_slam.js')>;

/** Instantiates the package's runs module (the long runs and the real-data replay), once per page, on the first call. */
export declare function initRuns(): Promise<typeof import('../runs/ekf_slam_runs.js')>;

/** Every element's definition (what the README's tables and custom-elements.json show). */
export declare const ELEMENTS: readonly {
  tag: string;
  title: string;
  api: string;
  attributes: readonly {
    name: string;
    field?: string;
    aliases?: readonly string[];
    type:
      | { kind: 'number'; min: number; max: number; integer?: boolean; unit?: string }
      | { kind: 'stops'; values: readonly number[]; unit?: string }
      | { kind: 'choice'; values: readonly string[] }
      | { kind: 'flag' }
      | { kind: 'url' };
    default: number | string | boolean | null;
    defaultText?: string;
    description: string;
  }[];
  runs: readonly { name: string; attribute: string; description: string }[];
}[];

declare global {
  interface HTMLElementTagNameMap {
${decls.map((d) => `    '${d.tagName}': ${d.name};`).join('\n')}
  }
}
`;
}

/** widgets/api-types.d.ts: web/src/api-types.ts's declarations, importing the package's
 * own modules. */
export function apiTypes() {
  const source = readFileSync(new URL('../web/src/api-types.ts', import.meta.url), 'utf8');
  const { outputText, diagnostics } = ts.transpileDeclaration(source, {
    fileName: 'api-types.ts',
    compilerOptions: { target: ts.ScriptTarget.ES2022, module: ts.ModuleKind.ESNext, strict: true },
  });
  if (diagnostics?.length) throw new Error(`api-types.ts: ${diagnostics.map((d) => ts.flattenDiagnosticMessageText(d.messageText, '\n')).join('; ')}`);
  const out = outputText.replaceAll("'../../pkg/ekf_slam.js'", "'../ekf_slam.js'").replaceAll("'../../pkg/runs/ekf_slam_runs.js'", "'../runs/ekf_slam_runs.js'");
  if (out.includes('../../pkg')) throw new Error('api-types.ts imports a module of pkg/ other than its two');
  return `// Generated from web/src/api-types.ts by scripts/element-docs.mjs; do not edit.\n${out}`;
}

/** A framework's props for one element: its writable properties (the attributes'), typed
 * as the manifest says. */
const writable = (d) => d.members.filter((x) => !x.readonly);

/** widgets/jsx.d.ts: React 19 sets a custom element's known properties and listens for
 * its events through `on` + the event's name (`onekf-run-done`). */
export function jsxTypes(m) {
  const decls = declarationsOf(m);
  return `// Generated from custom-elements.json by scripts/element-docs.mjs; do not edit.
// The elements in React 19's JSX: \`import type {} from 'ekf-slam/widgets/jsx';\` once in a
// project (or list it in tsconfig's "types"). React sets each property the element has and
// adds a listener for each \`on<event name>\` prop: \`<ekf-nees-chart runs={12}
// onekf-run-done={(e) => …} />\`.
import type { DetailedHTMLProps, HTMLAttributes } from 'react';
import type { ${decls.map((d) => `${d.name}, ${d.name}EventMap`).join(', ')} } from './index.js';

/** \`on\` + the name of each of the element's own events. */
type EkfEvents<E, Map> = { [K in keyof Map as K extends \`ekf-\${string}\` ? \`on\${K & string}\` : never]?: (this: E, event: Map[K]) => void };

type EkfProps<E, Props, Map> = DetailedHTMLProps<HTMLAttributes<E>, E> & Partial<Props> & EkfEvents<E, Map>;

declare module 'react' {
  namespace JSX {
    interface IntrinsicElements {
${decls
  .map(
    (d) =>
      `      '${d.tagName}': EkfProps<${d.name}, { ${writable(d)
        .map((x) => `${x.name}: ${d.name}['${x.name}']`)
        .join('; ')} }, ${d.name}EventMap>;`,
  )
  .join('\n')}
    }
  }
}
`;
}

/** The Vue prop of an event listener: \`@ekf-run-done\` → \`onEkfRunDone\`. */
const vueListener = (event) => `on${event.replace(/(^|-)([a-z])/g, (_, __, c) => c.toUpperCase())}`;

/** widgets/vue.d.ts: the elements as Vue's GlobalComponents, so templates type-check their
 * props (\`:seed="3"\`, which Vue sets as the property) and listeners (\`@ekf-run-done\`). */
export function vueTypes(m) {
  const decls = declarationsOf(m);
  const props = (d) =>
    [
      ...writable(d).map((x) => `${x.name}?: ${d.name}['${x.name}']`),
      ...d.events.map((e) => `${vueListener(e.name)}?: (event: ${d.name}EventMap['${e.name}']) => void`),
    ].join('; ');
  return `// Generated from custom-elements.json by scripts/element-docs.mjs; do not edit.
// The elements in Vue templates: \`import type {} from 'ekf-slam/widgets/vue';\` once in a
// project. Tell Vue's compiler they are custom elements (\`compilerOptions.isCustomElement:
// (tag) => tag.startsWith('ekf-')\`): Vue then sets each bound prop as the element's
// property and each \`@ekf-…\` listener on the element.
import type { DefineComponent } from 'vue';
import type { ${decls.map((d) => `${d.name}, ${d.name}EventMap`).join(', ')} } from './index.js';

declare module 'vue' {
  interface GlobalComponents {
${decls.map((d) => `    '${d.tagName}': DefineComponent<{ ${props(d)} }>;`).join('\n')}
  }
}
`;
}
