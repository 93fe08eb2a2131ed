// One wasm initialisation per page: every widget awaits the same promise, so the
// module is fetched, compiled and instantiated once however many widgets a page embeds.
// Workers cannot share this instance (each has its own global scope) and call
// `initWasm` themselves.
import init, * as ekf from '../../pkg/ekf_slam.js';

export type Ekf = typeof ekf;

let ready: Promise<Ekf> | null = null;

export function initWasm(): Promise<Ekf> {
  // No argument: wasm-bindgen resolves `ekf_slam_bg.wasm` next to its own module with
  // `new URL(…, import.meta.url)`, which Vite rewrites to the emitted asset.
  ready ??= init().then(() => ekf);
  return ready;
}
