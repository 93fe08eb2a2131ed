// The module that defines every custom element: the page's one script (`ekf-widgets.js`
// in web/dist) and the package's `ekf-slam/widgets`. Each element is also its own module
// (`ekf-slam/widgets/loop-lab`, …) that defines just that one. Every widget shares the
// page's single wasm instance (see wasm.ts); the workers instantiate its compiled module.
export { EkfLoopLab } from './loop-lab';
export { EkfNeesChart } from './nees-chart';
export { EkfScalingMeter } from './scaling-meter';
export { EkfPoisonedWeb } from './poisoned-web';
export { EkfRealData } from './real-data';
export { EkfFigures } from './figures';
export { initWasm, initRuns } from './wasm';
export { ELEMENTS } from './attributes';
