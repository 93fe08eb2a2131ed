// Adapters from the wasm package's lab classes to the small shapes the widgets draw.
// This is the one file that knows the wasm API's names; it converts, it never estimates.
import type { Ekf } from './wasm';

export type Pose = { x: number; y: number; theta: number };
export type Landmark = { id: number; x: number; y: number; cxx: number; cxy: number; cyy: number };
export type Point = { x: number; y: number };

/* eslint-disable @typescript-eslint/no-explicit-any */
type Any = any;

export interface LoopFrame {
  step: number;
  lap: number;
  truth: Pose;
  pose: Pose;
  /** Σxx, row-major 3×3. */
  poseCov: Float64Array;
  landmarks: Landmark[];
  claimedSigma: number;
  mapRmse: number;
  poseSigma: number;
  /** Ids of the landmarks measured this step. */
  seen: number[];
}

export class LoopLabView {
  private lab: Any;
  readonly beacons: Point[];

  constructor(ekf: Ekf, cfg: { seed: number; loopLength: number; diagonalOnly: boolean }) {
    const E = ekf as Any;
    this.lab = new E.LoopLab({ seed: cfg.seed, loopLength: cfg.loopLength, diagonalOnly: cfg.diagonalOnly });
    this.beacons = toPoints(this.lab.beacons());
  }

  /** Advances k steps and returns the snapshot of the last one. */
  step(k: number): LoopFrame {
    const s = this.lab.step(k);
    return this.frame(s);
  }

  frame(s: Any): LoopFrame {
    const mu: Float64Array = this.lab.mean();
    const ids: Uint32Array = this.lab.landmarkIds();
    const landmarks: Landmark[] = [];
    for (let j = 0; j < ids.length; j++) {
      const c: Float64Array = this.lab.landmarkCovariance(j);
      landmarks.push({ id: ids[j], x: mu[3 + 2 * j], y: mu[4 + 2 * j], cxx: c[0], cxy: c[1], cyy: c[3] });
    }
    return {
      step: s.step,
      lap: s.lap ?? 0,
      truth: toPose(s.truth),
      pose: toPose(s.pose),
      poseCov: this.lab.poseCovariance(),
      landmarks,
      claimedSigma: s.claimedMapSigma,
      mapRmse: s.mapRmse,
      poseSigma: s.poseSigma,
      seen: Array.from(s.seen ?? []),
    };
  }

  correlation(): { dim: number; data: Float64Array } {
    const data: Float64Array = this.lab.correlation();
    return { dim: Math.round(Math.sqrt(data.length)), data };
  }

  get stepsPerLap(): number {
    return this.lab.stepsPerLap;
  }

  free(): void {
    this.lab.free();
  }
}

function toPose(p: Any): Pose {
  if (Array.isArray(p) || ArrayBuffer.isView(p)) {
    const a = p as ArrayLike<number>;
    return { x: a[0], y: a[1], theta: a[2] };
  }
  return { x: p.x, y: p.y, theta: p.theta };
}

function toPoints(a: Any): Point[] {
  if (ArrayBuffer.isView(a)) {
    const f = a as Float64Array;
    const out: Point[] = [];
    for (let i = 0; i + 1 < f.length; i += 2) out.push({ x: f[i], y: f[i + 1] });
    return out;
  }
  return (a as Any[]).map((p) => (Array.isArray(p) ? { x: p[0], y: p[1] } : { x: p.x, y: p.y }));
}

export { toPose, toPoints };

export interface NeesRequest {
  id: number;
  seed: number;
  loopLength: number;
  runs: number;
}

export interface NeesResult {
  steps: Float64Array;
  /** Mean pose NEES over the runs, per step. */
  mean: Float64Array;
  /** One run's NEES per step (run 0). */
  single: Float64Array;
  /** 95% band of the M-run mean of χ²(3), and of a single run. */
  band: [number, number];
  singleBand: [number, number];
  insideFraction: number;
  singleInsideFraction: number;
  lastThirdMean: number;
}

/** Runs the NeesLab to completion in chunks of about 40 ms, reporting progress. */
export function neesRun(ekf: Ekf, req: NeesRequest, progress: (f: number) => void): NeesResult {
  const E = ekf as Any;
  const lab = new E.NeesLab({ seed: req.seed, loopLength: req.loopLength, runs: req.runs });
  try {
    let budget = 200;
    let fraction = 0;
    while (fraction < 1) {
      const t = performance.now();
      fraction = lab.advance(budget);
      progress(fraction);
      const dt = performance.now() - t;
      // Keep chunks near 40 ms: long enough to amortise the message, short enough for a
      // smooth bar.
      if (dt > 0) budget = Math.max(10, Math.min(100000, Math.round((budget * 40) / dt)));
    }
    const mean: Float64Array = lab.meanNees();
    const single: Float64Array = lab.runNees(0);
    const steps = new Float64Array(mean.length).map((_, i) => i + 1);
    const band = Array.from(lab.band()) as [number, number];
    const singleBand = Array.from(lab.singleRunBand()) as [number, number];
    return {
      steps,
      mean,
      single,
      band,
      singleBand,
      insideFraction: lab.insideFraction(),
      singleInsideFraction: lab.singleInsideFraction(),
      lastThirdMean: lab.lastThirdMean(),
    };
  } finally {
    lab.free();
  }
}

export interface ScalingPoint {
  n: number;
  dim: number;
  /** Seconds per observation update, median of repeated timings. */
  seconds: number;
  /** Σ entries the update wrote (the Rust counter). */
  entries: number;
  /** Bytes the filter's Σ occupies. */
  sigmaBytes: number;
  reps: number;
}

/** Builds the Rust ScalingMeter at N landmarks and times its observation update with the
 * browser's clock until at least `minMs` have elapsed (the clock is coarse: 0.1 ms in a
 * page that is not cross-origin isolated, so small N are repeated many times). */
export function scalingPoint(ekf: Ekf, n: number, seed: number, minMs: number): ScalingPoint {
  const E = ekf as Any;
  const meter = new E.ScalingMeter({ landmarks: n, seed });
  try {
    const dim: number = meter.dim;
    meter.update(); // warm-up: first touch of the pages, JIT tiers
    const samples: number[] = [];
    let reps = 0;
    let total = 0;
    let entries = 0;
    while (total < minMs || samples.length < 3) {
      const e0 = Number(meter.entriesTouched);
      let k = 0;
      const t0 = performance.now();
      let t1 = t0;
      // Batch updates until the clock has moved by a few ms, so one sample is far above
      // its resolution.
      while (t1 - t0 < Math.min(5, minMs)) {
        meter.update();
        k++;
        t1 = performance.now();
      }
      entries = (Number(meter.entriesTouched) - e0) / k;
      samples.push((t1 - t0) / k);
      reps += k;
      total += t1 - t0;
      if (samples.length >= 9) break;
    }
    samples.sort((a, b) => a - b);
    return {
      n,
      dim,
      seconds: samples[samples.length >> 1] / 1000,
      entries,
      sigmaBytes: Number(meter.sigmaBytes),
      reps,
    };
  } finally {
    meter.free();
  }
}

export interface WebLandmark extends Landmark {
  existence: number;
  duplicate: boolean;
  falseLandmark: boolean;
  origin: number | null;
}

export interface Candidate {
  id: number;
  x: number;
  y: number;
  cxx: number;
  cxy: number;
  cyy: number;
  sightings: number;
}

export interface WebEventLine {
  step: number;
  kind: string;
  landmark?: number;
  candidate?: number;
  nis?: number;
  beacon: number | null;
  wrong: boolean;
}

export interface PoisonedFrame {
  step: number;
  truth: Pose;
  pose: Pose;
  poseCov: Float64Array;
  gate: number;
  newThreshold: number;
  landmarks: WebLandmark[];
  candidates: Candidate[];
  counters: {
    landmarks: number;
    candidates: number;
    duplicates: number;
    falseLandmarks: number;
    wrongAssociations: number;
    retirements: number;
    births: number;
    matches: number;
    rejections: number;
  };
  events: WebEventLine[];
  /** Detections of this step in the robot frame, with their true label (null: clutter). */
  detections: { r: number; phi: number; beacon: number | null }[];
}

export interface PoisonedSettings {
  seed: number;
  loopLength: number;
  clutterRate: number;
  gate: number;
  provisional: boolean;
}

export class PoisonedView {
  private lab: Any;
  readonly beacons: Point[];

  constructor(ekf: Ekf, cfg: PoisonedSettings) {
    const E = ekf as Any;
    this.lab = new E.PoisonedWeb({
      seed: cfg.seed,
      loopLength: cfg.loopLength,
      clutterRate: cfg.clutterRate,
      gate: cfg.gate,
      provisional: cfg.provisional,
    });
    this.beacons = toPoints(this.lab.beacons());
  }

  /** Advances one step and returns its snapshot; `full` also reads the map. */
  step(): PoisonedFrame {
    const s = this.lab.step(1);
    const mu: Float64Array = this.lab.mean();
    const status: Any[] = this.lab.landmarks();
    const landmarks: WebLandmark[] = status.map((st: Any, j: number) => {
      const c: Float64Array = this.lab.landmarkCovariance(j);
      return {
        id: st.id,
        x: mu[3 + 2 * j],
        y: mu[4 + 2 * j],
        cxx: c[0],
        cxy: c[1],
        cyy: c[3],
        existence: st.existence,
        duplicate: st.duplicate,
        falseLandmark: st.falseLandmark,
        origin: st.origin ?? null,
      };
    });
    const candidates: Candidate[] = (this.lab.candidates() as Any[]).map((c: Any) => ({
      id: c.id,
      x: c.position[0],
      y: c.position[1],
      cxx: c.covariance[0],
      cxy: c.covariance[1],
      cyy: c.covariance[3],
      sightings: c.sightings,
    }));
    return {
      step: s.step,
      truth: toPose(s.truePose),
      pose: toPose(s.pose),
      poseCov: this.lab.poseCovariance(),
      gate: s.gate,
      newThreshold: s.newThreshold,
      landmarks,
      candidates,
      counters: {
        landmarks: s.landmarkCount,
        candidates: s.candidateCount,
        duplicates: s.duplicates,
        falseLandmarks: s.falseLandmarks,
        wrongAssociations: s.wrongAssociations,
        retirements: s.retirements,
        births: s.births,
        matches: s.matches,
        rejections: s.rejections,
      },
      events: (s.events as Any[]).map((e: Any) => ({
        step: s.step,
        kind: e.kind,
        landmark: e.landmark,
        candidate: e.candidate,
        nis: e.nis,
        beacon: e.beacon ?? null,
        wrong: !!e.wrong,
      })),
      detections: (s.detections as Any[]).map((d: Any) => ({ r: d.r ?? d.range, phi: d.phi ?? d.bearing, beacon: d.beacon ?? null })),
    };
  }

  get stepsPerLap(): number {
    return this.lab.stepsPerLap;
  }

  free(): void {
    this.lab.free();
  }
}
