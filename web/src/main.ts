// The one module a course page loads: it defines every custom element. Each widget
// shares the page's single wasm instance (see wasm.ts); the workers start their own.
export { EkfLoopLab } from './loop-lab';
export { EkfNeesChart } from './nees-chart';
export { EkfScalingMeter } from './scaling-meter';
export { EkfPoisonedWeb } from './poisoned-web';
export { initWasm } from './wasm';
export { EkfRealData } from './real-data';
