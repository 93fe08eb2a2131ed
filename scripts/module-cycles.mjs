#!/usr/bin/env node
// Fails when the modules of a Rust crate import each other in a cycle (stage 10 runs it on
// the core crate, src/). A module is a file; an edge A → B means that A names an item that
// B defines, through a `use` or a `crate::`/`super::`/`self::` path in its code. Paths are
// resolved through re-exports (`pub use`) to the module that defines the item, and a
// module's `pub use` of its own descendants is a facade, not an edge. Comments and string
// literals are stripped first, so a doc link names nothing.
//   node scripts/module-cycles.mjs [SRC_DIR]     default: src
// Prints every cycle (each strongly connected component of more than one module, with one
// cycle through it) and exits 1 if there is any; else prints the module and edge counts.
// MODULE_CYCLES_WHY=1 also prints every edge with the path that makes it.
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, relative, sep } from 'node:path';

const root = process.argv[2] ?? 'src';

/** Every .rs file below `dir`. */
function files(dir) {
  return readdirSync(dir).flatMap((name) => {
    const p = join(dir, name);
    return statSync(p).isDirectory() ? files(p) : p.endsWith('.rs') ? [p] : [];
  });
}

/** The module path of a file: src/lib.rs → [], src/filter/mod.rs → [filter], src/filter/psd.rs → [filter, psd]. */
function modulePath(file) {
  const parts = relative(root, file).split(sep);
  const last = parts.pop().replace(/\.rs$/, '');
  if (last !== 'mod' && !(parts.length === 0 && (last === 'lib' || last === 'main'))) parts.push(last);
  return parts;
}

/** The text without comments, string and char literals (replaced by spaces or empty literals). */
function strip(text) {
  let out = '';
  let i = 0;
  while (i < text.length) {
    const c = text[i];
    const next = text[i + 1];
    if (c === '/' && next === '/') {
      while (i < text.length && text[i] !== '\n') i++;
    } else if (c === '/' && next === '*') {
      let depth = 1;
      i += 2;
      while (i < text.length && depth > 0) {
        if (text[i] === '/' && text[i + 1] === '*') (depth++, (i += 2));
        else if (text[i] === '*' && text[i + 1] === '/') (depth--, (i += 2));
        else i++;
      }
      out += ' ';
    } else if (c === 'r' && /^r#*"/.test(text.slice(i, i + 300)) && !/\w/.test(text[i - 1] ?? '')) {
      const hashes = /^r(#*)"/.exec(text.slice(i))[1];
      const end = text.indexOf('"' + hashes, i + 2 + hashes.length);
      i = end < 0 ? text.length : end + 1 + hashes.length;
      out += '""';
    } else if (c === '"') {
      i++;
      while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
      i++;
      out += '""';
    } else if (c === "'" && /^'(\\.|[^\\'])'/.test(text.slice(i, i + 12))) {
      i += /^'(\\.|[^\\'])'/.exec(text.slice(i))[0].length;
      out += "' '";
    } else if (c === "'" && /^'\\u\{[0-9a-fA-F]+\}'/.test(text.slice(i, i + 12))) {
      i += /^'\\u\{[0-9a-fA-F]+\}'/.exec(text.slice(i))[0].length;
      out += "' '";
    } else {
      out += c;
      i++;
    }
  }
  return out;
}

/** The leaves of a use tree `a::{b, c::{d as e, *}}`: each as its path segments (`*` and `self` kept). */
function useLeaves(tree) {
  tree = tree.replace(/\s+as\s+\w+/g, '').replace(/\s+/g, '');
  const leaves = [];
  (function walk(prefix, t) {
    const brace = t.indexOf('{');
    if (brace < 0) {
      leaves.push([...prefix, ...t.split('::').filter(Boolean)]);
      return;
    }
    const head = t.slice(0, brace).split('::').filter(Boolean);
    const body = t.slice(brace + 1, t.lastIndexOf('}'));
    let depth = 0;
    let start = 0;
    for (let k = 0; k <= body.length; k++) {
      const ch = body[k];
      if (ch === '{') depth++;
      else if (ch === '}') depth--;
      else if ((ch === ',' || k === body.length) && depth === 0) {
        const part = body.slice(start, k);
        if (part) walk([...prefix, ...head], part);
        start = k + 1;
      }
    }
  })([], tree);
  return leaves;
}

const key = (path) => path.join('::');
const modules = new Map(); // module key → { file, path, defines: Set, reexports: [[name, leaf]], uses: [leaf], code }
for (const file of files(root)) {
  const path = modulePath(file);
  modules.set(key(path), { file, path, code: strip(readFileSync(file, 'utf8')) });
}

const ITEM = /\b(?:struct|enum|union|trait|type|fn|const|static|mod)\s+([A-Za-z_]\w*)|macro_rules!\s*([A-Za-z_]\w*)/g;
for (const m of modules.values()) {
  m.defines = new Set([...m.code.matchAll(ITEM)].map((x) => x[1] ?? x[2]));
  m.reexports = new Map(); // name → absolute-or-relative leaf, resolved later
  m.uses = [];
  for (const u of m.code.matchAll(/(\bpub(?:\s*\([^)]*\))?\s+)?\buse\s+([^;]+);/g)) {
    for (const leaf of useLeaves(u[2])) {
      const last = leaf[leaf.length - 1];
      if (u[1] && last !== '*') m.reexports.set(last === 'self' ? leaf[leaf.length - 2] : last, leaf);
      m.uses.push({ leaf, pub: Boolean(u[1]) });
    }
  }
  // Paths in code: crate::a::b, super::a, self::a (a use statement's own paths are matched too; harmless).
  for (const p of m.code.matchAll(/\b(crate|super|self)((?:::[A-Za-z_]\w*)+)/g)) {
    m.uses.push({ leaf: [p[1], ...p[2].split('::').filter(Boolean)], pub: false, inline: true });
  }
}

/** The absolute segments of `leaf` seen from module `from`, or null for an external crate. */
function absolute(from, leaf) {
  let base;
  let rest = leaf;
  if (leaf[0] === 'crate') (base = []), (rest = leaf.slice(1));
  else if (leaf[0] === 'super' || leaf[0] === 'self') {
    base = [...from];
    while (rest[0] === 'super' || rest[0] === 'self') {
      if (rest[0] === 'super') base.pop();
      rest = rest.slice(1);
    }
  } else if (modules.has(key([...from, leaf[0]]))) base = [...from];
  else return null; // an extern crate (nalgebra, serde, std, …) or a name in scope
  return [...base, ...rest];
}

/** The module that defines what `abs` names: the deepest module prefix, then through its re-exports. */
function definer(abs, seen = new Set()) {
  let k = abs.length;
  while (k > 0 && !modules.has(key(abs.slice(0, k)))) k--;
  const mod = abs.slice(0, k);
  const m = modules.get(key(mod));
  const item = abs[k];
  if (item === undefined || item === '*' || item === 'self' || m.defines.has(item)) return key(mod);
  const via = m.reexports.get(item);
  if (via && !seen.has(key(mod) + '#' + item)) {
    seen.add(key(mod) + '#' + item);
    const target = absolute(mod, via);
    if (target) return definer([...target.slice(0, -1), via[via.length - 1] === 'self' ? target[target.length - 2] : target[target.length - 1], ...abs.slice(k + 1)].filter((s) => s !== 'self'), seen);
  }
  return key(mod);
}

const isDescendant = (a, b) => b.length > a.length && key(b.slice(0, a.length)) === key(a);
const edges = new Map([...modules.keys()].map((k) => [k, new Set()]));
for (const [k, m] of modules) {
  for (const { leaf, pub } of m.uses) {
    const abs = absolute(m.path, leaf);
    if (!abs) continue;
    const target = definer(abs);
    if (target === k) continue;
    if (pub && isDescendant(m.path, modules.get(target).path)) continue; // a facade's re-export
    edges.get(k).add(target);
    if (process.env.MODULE_CYCLES_WHY) console.log(`${k || 'lib'} → ${target || 'lib'}: ${leaf.join('::')}`);
  }
}

// Tarjan's strongly connected components.
let index = 0;
const stack = [];
const info = new Map();
const components = [];
function connect(v) {
  info.set(v, { index, low: index, onStack: true });
  index++;
  stack.push(v);
  for (const w of edges.get(v)) {
    if (!info.has(w)) {
      connect(w);
      info.get(v).low = Math.min(info.get(v).low, info.get(w).low);
    } else if (info.get(w).onStack) info.get(v).low = Math.min(info.get(v).low, info.get(w).index);
  }
  if (info.get(v).low === info.get(v).index) {
    const c = [];
    let w;
    do {
      w = stack.pop();
      info.get(w).onStack = false;
      c.push(w);
    } while (w !== v);
    components.push(c);
  }
}
for (const v of edges.keys()) if (!info.has(v)) connect(v);

/** One cycle through `start` inside component `comp` (breadth-first, shortest). */
function cycleThrough(start, comp) {
  const inComp = new Set(comp);
  const prev = new Map([[start, null]]);
  const queue = [start];
  while (queue.length) {
    const v = queue.shift();
    for (const w of edges.get(v)) {
      if (!inComp.has(w)) continue;
      if (w === start) {
        const path = [v];
        for (let u = prev.get(v); u !== null; u = prev.get(u)) path.unshift(u);
        return [...path, start];
      }
      if (!prev.has(w)) (prev.set(w, v), queue.push(w));
    }
  }
  return [start];
}

const name = (k) => relative('.', modules.get(k).file);
const cycles = components.filter((c) => c.length > 1);
if (cycles.length) {
  for (const c of cycles) {
    console.error(`module-cycles: ${c.length} modules import each other: ${c.map(name).sort().join(', ')}`);
    console.error(`  for one: ${cycleThrough(c.sort()[0], c).map(name).join(' → ')}`);
  }
  console.error(`module-cycles: break each cycle (move what both sides need to one of them, or below both)`);
  process.exit(1);
}
const edgeCount = [...edges.values()].reduce((n, s) => n + s.size, 0);
console.log(`module-cycles: ${modules.size} modules of ${root}/, ${edgeCount} edges, no cycle`);
