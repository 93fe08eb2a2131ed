// scripts/module-cycles.mjs, the stage-10 check that no two Rust modules of a crate import
// each other: it finds a cycle through a re-export and through a `super::` path, and it
// passes a crate whose parent only re-exports its children.
import test from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const script = fileURLToPath(new URL('../../scripts/module-cycles.mjs', import.meta.url));

/** Runs the check over a crate made of `files` ({ 'lib.rs': '…', 'a/mod.rs': '…' }). */
function check(t, files) {
  const dir = mkdtempSync(join(tmpdir(), 'module-cycles-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  for (const [name, text] of Object.entries(files)) {
    mkdirSync(join(dir, name, '..'), { recursive: true });
    writeFileSync(join(dir, name), text);
  }
  const r = spawnSync(process.execPath, [script, dir], { encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

const parent = 'pub mod a;\npub mod b;\npub use a::Alpha;\npub use b::{Beta, beta};\n';

test('a parent that re-exports its children, and one-way imports, pass', (t) => {
  const r = check(t, {
    'lib.rs': 'pub mod m;\n',
    'm/mod.rs': parent,
    'm/a.rs': 'use super::Beta;\n/// Names [`crate::m::a::Alpha`] and super::Alpha in a comment only.\npub struct Alpha(Beta);\n',
    'm/b.rs': 'pub struct Beta;\npub fn beta() -> &\'static str { "use super::Alpha;" }\n',
  });
  assert.equal(r.status, 0, r.out);
  assert.match(r.out, /no cycle/);
});

test('a cycle through a parent\'s re-export fails, naming both files', (t) => {
  const r = check(t, {
    'lib.rs': 'pub mod m;\n',
    'm/mod.rs': parent,
    'm/a.rs': 'use super::Beta;\npub struct Alpha(Beta);\n',
    'm/b.rs': 'pub struct Beta;\npub fn beta() -> usize { core::mem::size_of::<crate::m::Alpha>() }\n',
  });
  assert.equal(r.status, 1, r.out);
  assert.match(r.out, /2 modules import each other: .*m\/a\.rs, .*m\/b\.rs/);
});

test('a cycle of three through super:: paths and a nested use tree fails', (t) => {
  const r = check(t, {
    'lib.rs': 'mod x;\nmod y;\nmod z;\n',
    'x.rs': 'use crate::{y::{Why as W}, z};\npub struct Ex(W, z::Zed);\n',
    'y.rs': 'pub struct Why;\n',
    'z.rs': 'pub struct Zed;\nfn f() -> super::x::Ex { todo!() }\n',
  });
  // x → y, x → z, z → x: x and z form the cycle, y is outside it.
  assert.equal(r.status, 1, r.out);
  assert.match(r.out, /2 modules import each other: .*x\.rs, .*z\.rs/);
});
