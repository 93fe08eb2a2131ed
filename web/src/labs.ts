// Adapters from the wasm package's lab classes to the small shapes the widgets draw:
// they convert, they never estimate.
import type { Ekf } from './wasm';
import type {
  LoopLab,
  LoopSnapshot,
  PoisonedWeb,
  PoisonedWebConfig,
  PoisonedSnapshot,
  World,
  LandmarkStatus,
  CandidateInfo,
  ScalingPoint as WasmScalingPoint,
  ScalingFit as WasmScalingFit,
  NeesLabConfig,
  NeesSnapshot,
} from '../../pkg/ekf_slam.js';
import type { NeesMonteCarloResult } from '../../pkg/runs/ekf_slam_runs.js';

export type Pose = { x: number; y: number; theta: number };
export type Landmark = { id: number; x: number; y: number; cxx: number; cxy: number; cyy: number };
export type Point = { x: number; y: number };

const pose = (p: ArrayLike<number>): Pose => ({ x: p[0], y: p[1], theta: p[2] });

/** What every frame of a lab that drives the lap carries: where it is in the run, where
 * the robot truly is and where the filter puts it. */
export interface LapFrame {
  step: number;
  laps: number;
  truth: Pose;
  pose: Pose;
  /** Σxx, row-major 3×3. */
  poseCov: ArrayLike<number>;
}

/** The lap part of a lab's snapshot, with the pose covariance read by the caller. */
function lapFrame(
  s: { step: number; laps: number; truePose: ArrayLike<number>; pose: ArrayLike<number> },
  poseCov: ArrayLike<number>,
): LapFrame {
  return { step: s.step, laps: s.laps, truth: pose(s.truePose), pose: pose(s.pose), poseCov };
}

function landmarksOf(lab: LoopLab | PoisonedWeb): Landmark[] {
  const ids = lab.landmarkIds();
  const out: Landmark[] = [];
  for (let j = 0; j < ids.length; j++) {
    const m = lab.landmarkMean(j);
    const c = lab.landmarkCovariance(j);
    out.push({ id: ids[j], x: m[0], y: m[1], cxx: c[0], cxy: c[1], cyy: c[3] });
  }
  return out;
}

// ------------------------------------------------------------------ w14.1

export interface LoopFrame extends LapFrame {
  /** The map's blocks (empty unless the frame was read with the map). */
  landmarks: Landmark[];
  /** N, the landmarks in the map. */
  landmarkCount: number;
  /** dim Σ = 3 + 2N. */
  dim: number;
  claimedSigma: number;
  mapRmse: number;
  poseSigma: number;
  headingSigma: number;
  blindSteps: number;
  /** Ids (= beacon indices) of the landmarks detected in the last frame. */
  seen: number[];
}

export class LoopLabView {
  private lab: LoopLab;
  readonly world: World;

  constructor(ekf: Ekf, cfg: { seed: number; loopLength: number; diagonalOnly: boolean }) {
    this.lab = new ekf.LoopLab({ seed: cfg.seed, straightLengthM: cfg.loopLength, diagonalOnly: cfg.diagonalOnly });
    this.world = this.lab.world();
  }

  /** Advances k frames (0: just reads); `full` also reads the map's blocks. */
  step(k: number, full: boolean): LoopFrame {
    const s: LoopSnapshot = this.lab.step(k);
    return {
      ...lapFrame(s, s.poseCovariance),
      landmarks: full ? landmarksOf(this.lab) : [],
      landmarkCount: s.landmarkCount,
      dim: this.lab.dim,
      claimedSigma: s.claimedMapSigmaM,
      mapRmse: s.mapRmseM,
      poseSigma: s.poseSigmaM,
      headingSigma: s.headingSigmaRad,
      blindSteps: s.blindSteps,
      seen: s.detections.filter((d) => d.beacon !== undefined).map((d) => d.beacon as number),
    };
  }

  landmarks(): Landmark[] {
    return landmarksOf(this.lab);
  }

  /** Σ's correlation matrix, dim × dim row-major, with the landmark ids in the order of
   * their blocks (their order of birth). */
  correlation(): { dim: number; data: Float64Array; ids: Uint32Array } {
    return { dim: this.lab.dim, data: this.lab.correlation(), ids: this.lab.landmarkIds() };
  }

  free(): void {
    this.lab.free();
  }
}

// ------------------------------------------------------------------ w14.2

/** Where the filter linearizes: the textbook EKF and the chapter's first exit's two variants. */
export type Linearization = NonNullable<NeesLabConfig['linearization']>;
export const LINEARIZATIONS: readonly Linearization[] = ['standard', 'firstEstimates', 'rightInvariant'];

/** What a finished Monte Carlo reports from the lab's last snapshot, as the lab computes
 * it: the two bands, how much of the mean and of run 1 lies inside them, the means over
 * all steps and over the last third, the one rule of "leaves the band and stays out"
 * with the last step inside, and the runs a band of half the width needs. */
export const NEES_SUMMARY = [
  'band',
  'singleBand',
  'insideFraction',
  'overallMean',
  'lastThirdMean',
  'staysOut',
  'lastInsideStep',
  'singleInsideFraction',
  'singleInsideMeanBand',
  'runsForHalfBand',
] as const;

/** A finished Monte Carlo: its curves per step, and the summary of its last snapshot. */
export interface NeesResult extends Pick<NeesSnapshot, (typeof NEES_SUMMARY)[number]> {
  linearization: Linearization;
  steps: Float64Array;
  /** Mean pose NEES over the runs, per step. */
  mean: Float64Array;
  /** Run 0's NEES per step. */
  single: Float64Array;
}

/** A finished Monte Carlo as the chart draws it: the merge's curves (the NEES lab's, bit
 * for bit) with their steps, and the summary of the lab's last snapshot. */
export function neesResult(r: NeesMonteCarloResult, linearization: Linearization): NeesResult {
  const mean = Float64Array.from(r.meanNees);
  const single = Float64Array.from(r.singleRunNees);
  const steps = new Float64Array(mean.length).map((_, i) => i + 1);
  const summary = Object.fromEntries(NEES_SUMMARY.map((k) => [k, r.snapshot[k]])) as Pick<NeesSnapshot, (typeof NEES_SUMMARY)[number]>;
  return { linearization, steps, mean, single, ...summary };
}

// ------------------------------------------------------------------ w14.3

export type ScalingPoint = WasmScalingPoint;
/** ms ≈ c0 + c1 N + c2 N² and the log-log exponent, fitted by the Rust meter. */
export type ScalingFit = WasmScalingFit;

/** Builds the Rust ScalingMeter's dense filter at N landmarks and times `updates`
 * observation updates with this thread's performance.now(), `repeats` times over; the
 * fastest repeat is kept, because anything else sharing the machine only ever adds time.
 * A meter per point, freed at once: a meter holds its last filter (256 MB at N = 4000). */
export function scalingPoint(ekf: Ekf, n: number, seed: number, updates: number, repeats = 3): ScalingPoint {
  const meter = new ekf.ScalingMeter({ landmarkCounts: [n], seed });
  try {
    let best: ScalingPoint | null = null;
    for (let i = 0; i < repeats; i++) {
      const p = meter.measure(n, undefined, updates);
      if (!best || p.msPerUpdate < best.msPerUpdate) best = p;
    }
    return best!;
  } finally {
    meter.free();
  }
}

/** The Rust meter's fit over the points kept so far (null with fewer than three). */
export function scalingFit(ekf: Ekf, points: ScalingPoint[]): ScalingFit | null {
  return ekf.ScalingMeter.fitPoints(points) ?? null;
}

// ------------------------------------------------------------------ w14.4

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

/** The snapshot's counts the page shows, under the package's names. */
const COUNTERS = [
  'landmarkCount',
  'candidateCount',
  'duplicates',
  'falseLandmarks',
  'unmappedBeacons',
  'wrongAssociations',
  'retirements',
  'births',
  'matches',
  'rejections',
] as const;
export type PoisonedCounters = Pick<PoisonedSnapshot, (typeof COUNTERS)[number]>;

export interface PoisonedFrame extends LapFrame {
  gate: number;
  newThreshold: number;
  landmarks: WebLandmark[];
  candidates: Candidate[];
  counters: PoisonedCounters;
  /** The beacons detected but unmapped (no live landmark born from them), by index. */
  unmapped: number[];
  events: WebEventLine[];
  /** The last frame's detections in the robot frame, with their true label (null: clutter). */
  detections: { r: number; phi: number; beacon: number | null }[];
}

export interface PoisonedSettings {
  seed: number;
  loopLength: number;
  clutterRate: number;
  gate: number;
  provisional: boolean;
  /** How bare features are paired with the map (the package's default: individual ML). */
  association?: NonNullable<PoisonedWebConfig['association']>;
}

export class PoisonedView {
  private lab: PoisonedWeb;
  readonly world: World;

  constructor(ekf: Ekf, cfg: PoisonedSettings) {
    this.lab = new ekf.PoisonedWeb({
      seed: cfg.seed,
      straightLengthM: cfg.loopLength,
      clutterRate: cfg.clutterRate,
      gate: cfg.gate,
      provisional: cfg.provisional,
      ...(cfg.association ? { association: cfg.association } : {}),
    });
    this.world = this.lab.world();
  }

  /** Advances k frames (0: just reads); `full` also reads the map and the candidates. */
  step(k: number, full: boolean): PoisonedFrame {
    const s: PoisonedSnapshot = this.lab.step(k);
    let landmarks: WebLandmark[] = [];
    let candidates: Candidate[] = [];
    if (full) {
      const status: LandmarkStatus[] = this.lab.landmarks();
      landmarks = landmarksOf(this.lab).map((m, j) => ({
        ...m,
        existence: status[j].existence,
        duplicate: status[j].duplicate,
        falseLandmark: status[j].falseLandmark,
        origin: status[j].origin ?? null,
      }));
      candidates = this.lab.candidates().map((c: CandidateInfo) => ({
        id: c.id,
        x: c.position[0],
        y: c.position[1],
        cxx: c.covariance[0],
        cxy: c.covariance[1],
        cyy: c.covariance[3],
        sightings: c.sightings,
      }));
    }
    return {
      ...lapFrame(s, full ? this.lab.poseCovariance() : []),
      gate: s.gate,
      newThreshold: s.newThreshold,
      landmarks,
      candidates,
      counters: Object.fromEntries(COUNTERS.map((k) => [k, s[k]])) as PoisonedCounters,
      unmapped: s.unmapped,
      events: s.events.map((e) => ({
        step: s.step,
        kind: e.kind,
        landmark: 'landmark' in e ? e.landmark : undefined,
        candidate: 'candidate' in e ? e.candidate : undefined,
        nis: 'nis' in e ? e.nis : undefined,
        beacon: e.beacon ?? null,
        wrong: e.wrong,
      })),
      detections: s.detections.map((d) => ({ r: d.r, phi: d.phi, beacon: d.beacon ?? null })),
    };
  }

  free(): void {
    this.lab.free();
  }
}
