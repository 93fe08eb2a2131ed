// The base of the two widgets that step a seeded lab frame by frame (the loop lab and the
// poisoned web): the transport and the seed field, building the lab from the controls and
// replaying it to a step (in slices, so the page keeps drawing), the attributes every
// such lab has (seed, straight-length-m, laps, speed, autoplay), the map of the lab's
// world, playing in real time (the world's dt per frame), and announcing lap ends. A
// widget says how it lays itself out, which settings it reads, how its lab is built from
// them, what it records from a frame and how it draws.
import type { Bounds, World } from '../../pkg/ekf_slam.js';
import { initWasm, type Ekf } from './wasm';
import { h, reducedMotion } from './ui';
import { Widget } from './widget';
import type { AttributeValue } from './attributes';
import { Chunked } from './chunked';
import { Transport } from './transport';
import { mapView, strokeLap, type Viewport } from './draw';
import { sizeOf } from './theme';

/** What a stepped lab view offers: `step(k, withMap)` advances k frames and returns the last. */
export interface SteppedLab<F> {
  step(k: number, withMap: boolean): F;
  free(): void;
  readonly world: World;
}

export abstract class SteppedLabWidget<L extends SteppedLab<F>, F extends { step: number; laps: number }, Runs extends object> extends Widget<Runs> {
  protected lab: L | null = null;
  protected frame: F | null = null;
  protected ekf!: Ekf;
  /** Frames owed to real time but not yet stepped (a fraction of one). */
  private owed = 0;
  /** Whether frames are taken silently (a replay to the current step). */
  private replaying = false;

  protected readonly transport: Transport;
  private readonly work = this.bind(new Chunked((busy) => this.toggleAttribute('data-busy', busy)));
  /** Empty until the package is loaded: a seed the attribute leaves to the package is the package's. */
  private readonly seedField = h('input', { type: 'number', min: 0, max: 4294967295, step: 1, 'aria-label': 'Seed' });

  /** The step play last started from (−1 after a reset to step 0): a pause there is passed. */
  private resumedFrom = -1;
  /** The frame a replay or a jump is stepping to, and what runs once it is reached. */
  private target = 0;
  private fullDraw = false;
  private arrived: (() => void)[] = [];

  constructor() {
    super();
    const speed = this.spec.attributes.find((a) => a.name === 'speed')!;
    this.transport = this.bind(
      new Transport(this, {
        step: true,
        jump: { label: '+100 steps', title: 'advance 100 steps at once' },
        speed: { stops: speed.type.kind === 'stops' ? speed.type.values : [1], value: speed.default as number },
      }),
    );
  }

  /** The widget's content; `transport` is the transport row's controls, in order. */
  protected abstract layout(transport: HTMLElement[]): Node[];
  /** Copies the widget's own settings into their controls. */
  protected abstract readSettings(): void;
  /** The controls of settings within one world: a change replays the lab to the current step. */
  protected abstract settingControls(): HTMLInputElement[];
  /** Whether a change of setting `name` makes another world (the lab restarts at step 0)
   * rather than another setting in the same world (it replays to the current step). */
  protected abstract newWorld(name: string): boolean;
  /** A new lab from the controls. Throws on settings the lab refuses. */
  protected abstract createLab(ekf: Ekf): L;
  /** Writes the settings' `data-*` readouts: the lab built from them stands at the step
   * it was replayed to. */
  protected abstract settled(): void;
  /** Forgets what `record` kept of the previous lab. */
  protected abstract clear(): void;
  /** Takes one frame into the widget's trails and logs (the base has made it `frame`). */
  protected abstract record(f: F): void;
  /** Redraws; `full` also redraws what is costly and changes slowly. */
  protected abstract draw(full: boolean): void;
  /** What to say when lap `lap` ends at frame `f`. */
  protected abstract lapSummary(f: F, lap: number): string;
  /** The readouts an `ekf-lap` event carries for frame `f`. */
  protected abstract lapReadouts(f: F): unknown;
  /** The settings the lab runs with and what it shows at frame `f`, said after a replay:
   * a replay changes every readout at once, and the live region must not keep the old ones. */
  protected abstract replaySummary(f: F): string;
  /** The run's laps changed (the `laps` attribute). */
  protected lapsChanged(): void {}

  /** At the run's end the controls that step forward are off (Reset starts again). */
  private showEnd(): void {
    if (this.fault) return;
    const end = this.at >= this.maxSteps;
    for (const b of [this.transport.play, this.transport.step, this.transport.jump]) if (b) b.disabled = end;
  }

  /** Steps before the run's end at which playing pauses (a lap's last step, say). */
  protected pauseSteps(): number[] {
    return [];
  }
  /** The seed when the attribute leaves it to the package (its definition's default is
   * null). */
  protected packageSeed(_ekf: Ekf): number {
    throw new Error(`<${this.localName}> has no package default seed`);
  }

  protected async start(): Promise<void> {
    this.readSettings();
    this.box.append(...this.layout(this.transport.controls([], [h('label', {}, 'Seed', this.seedField)])));
    this.transport.setRate(this.num('speed'));
    this.ekf = await initWasm();
    this.readSeed();
    this.transport.wire({
      frame: (seconds) => this.tick(seconds),
      step: () => this.advance(1),
      jump: () => this.advance(100),
      reset: () => this.reset(0),
      playing: (p) => {
        if (p) this.resumedFrom = this.at;
        this.playing(p);
      },
    });
    this.seedField.addEventListener('change', () => this.reset(0));
    // Same seed, same noise: a changed setting replays the lab to the current step, so the
    // reader compares one world under two settings.
    for (const input of this.settingControls()) input.addEventListener('change', () => this.reset(this.at));
    this.onResize(() => this.draw(true));
    this.reset(0, false);
    this.startAutoplay();
  }

  private startAutoplay(): void {
    if (this.flag('autoplay') && !reducedMotion() && this.at < this.playEnd) this.transport.setPlaying(true);
  }

  protected settingChanged(name: string): void {
    // The next long run reads it.
    if (!this.lab || name === 'workers') return;
    if (name === 'speed') this.transport.setRate(this.num('speed'));
    else if (name === 'autoplay') {
      if (this.flag('autoplay')) this.startAutoplay();
      else this.transport.setPlaying(false);
    } else if (name === 'laps') {
      this.setData({ 'max-steps': this.maxSteps });
      this.lapsChanged();
      if (this.at >= this.maxSteps) this.transport.setPlaying(false);
      this.showEnd();
    } else {
      if (name === 'seed') this.readSeed();
      else this.readSettings();
      this.reset(this.newWorld(name) ? 0 : this.at);
    }
  }

  /** The lab's seed as the seed field holds it. */
  protected get worldSeed(): number {
    return Math.trunc(Number(this.seedField.value)) >>> 0;
  }

  /** Metres of straight of the lap (the `straight-length-m` setting). */
  protected get straightLength(): number {
    return this.num('straight-length-m');
  }

  /** The step of the frame on screen (0 before the first). */
  protected get at(): number {
    return this.frame?.step ?? 0;
  }

  /** The step of the frame on screen (0 before the first). */
  get step(): number {
    return this.at;
  }

  protected inUse(name: string): AttributeValue | undefined {
    if (name === 'seed') return this.worldSeed;
    if (name === 'speed') return this.transport.rate;
    return undefined;
  }

  protected packageDefault(name: string): number | null {
    return name === 'seed' && this.ekf ? this.packageSeed(this.ekf) : null;
  }

  /** A cleared map canvas fitted to the lab's world (the simulator's box around every
   * beacon and the whole lap) and to `include` (what the estimate has drawn, when given),
   * plus `margin` metres on each side, with the lap the simulator's controller follows
   * drawn under everything else. */
  protected lapMap(
    canvas: HTMLCanvasElement,
    margin = 0.8,
    include?: Bounds,
  ): { ctx: CanvasRenderingContext2D; v: Viewport; world: World } {
    const world = this.lab!.world;
    const w = world.bounds;
    const b = include
      ? {
          xmin: Math.min(w.xmin, include.xmin),
          xmax: Math.max(w.xmax, include.xmax),
          ymin: Math.min(w.ymin, include.ymin),
          ymax: Math.max(w.ymax, include.ymax),
        }
      : w;
    const box = { xmin: b.xmin - margin, xmax: b.xmax + margin, ymin: b.ymin - margin, ymax: b.ymax + margin };
    // The page may set the map's height; otherwise it follows the world's shape.
    const fixed = sizeOf(this, 'map');
    const { ctx, v } = mapView(canvas, box, fixed ?? 160, fixed ?? 420);
    strokeLap(ctx, v, world.lapPath, this.theme);
    return { ctx, v, world };
  }

  private readSeed(): void {
    const seed = this.setting('seed');
    this.seedField.value = String(seed === null ? this.packageSeed(this.ekf) : seed);
  }

  private get maxSteps(): number {
    return Math.round(this.num('laps') * this.stepsPerLap);
  }

  /** Frames of one lap (the package's `World.stepsPerLap`): lap k ends at step k × it. */
  protected get stepsPerLap(): number {
    return this.lab?.world.stepsPerLap ?? 500;
  }

  /** Where playing stops: the first pause after the step play resumed from (a pause
   * that play started on is behind it) and not behind the current step, or the run's end. */
  private get playEnd(): number {
    const at = this.at;
    return Math.min(this.maxSteps, ...this.pauseSteps().filter((s) => s > this.resumedFrom && s >= at));
  }

  protected halt(): void {
    this.transport.stop();
    this.work.cancel();
  }

  /** Off the page a replay is dropped where it stands: the lab is the one the settings
   * make, at an earlier step. */
  protected suspend(): void {
    if (this.replaying) {
      this.replaying = false;
      this.arrived = [];
      this.draw(true);
      this.settled();
    }
  }

  /** Rebuilds the lab from the controls and replays it silently to `toStep`, then (unless
   * `announce` is false: the first build, which changes nothing a reader had heard)
   * announces where it stands; a lab that refuses the settings shows its error. */
  protected reset(toStep: number, announce = true): void {
    this.work.cancel();
    this.arrived = [];
    const old = this.lab;
    this.lab = null;
    old?.free();
    try {
      this.lab = this.createLab(this.ekf);
    } catch (e) {
      this.fail(e, { todo: 'Change the settings back, or reload the page.' });
      return;
    }
    this.clearFault();
    this.frame = null;
    this.owed = 0;
    this.resumedFrom = toStep - 1;
    this.clear();
    this.take(this.lab.step(0, toStep === 0));
    const world = this.lab.world;
    this.setData({ 'straight-length-m': world.straightLengthM, seed: this.worldSeed, 'max-steps': this.maxSteps, 'steps-per-lap': this.stepsPerLap, dt: world.dt });
    this.replaying = true;
    this.seek(toStep, true, () => {
      this.replaying = false;
      this.settled();
      if (announce && this.frame) this.announce(`${toStep > 0 ? 'Replayed to' : 'Reset to'} step ${this.frame.step}. ${this.replaySummary(this.frame)}`);
    });
  }

  private take(f: F): void {
    const before = this.frame;
    this.frame = f;
    this.record(f);
    // Lap k ends at step k × stepsPerLap, where the package's seed pools read it too.
    const lap = Math.floor(f.step / this.stepsPerLap);
    if (!this.replaying && before && lap > Math.floor(before.step / this.stepsPerLap)) {
      const end = f.step >= this.maxSteps ? ' The run is complete.' : '';
      this.announce(this.lapSummary(f, lap) + end);
      this.emit('ekf-lap', { lap, step: f.step, readouts: this.lapReadouts(f) });
    }
  }

  private tick(seconds: number): boolean {
    if (this.lab && !this.work.busy) {
      this.owed += seconds / this.lab.world.dt;
      const k = Math.floor(this.owed);
      this.owed -= k;
      if (k > 0) this.seek(Math.min(this.playEnd, this.at + k), false);
    }
    return this.at < this.playEnd;
  }

  /** Advances k frames (not past the last step); during a replay, k frames past where
   * the replay ends. */
  private advance(k: number): void {
    this.seek(Math.min(this.maxSteps, (this.work.busy ? this.target : this.at) + k), true);
  }

  /** Steps the lab up to frame `end`, in slices of main-thread time, then draws (`full`:
   * the costly parts too) and runs `then`; only the last frame reads the map's blocks. A
   * seek while one runs moves its end. A lab error stops the widget with its message. */
  private seek(end: number, full: boolean, then?: () => void): void {
    const lab = this.lab;
    if (!lab) return;
    this.target = this.work.busy ? Math.max(this.target, end) : end;
    this.fullDraw = (this.work.busy && this.fullDraw) || full;
    if (then) this.arrived.push(then);
    if (this.work.busy) return;
    const finish = () => {
      const callbacks = this.arrived;
      this.arrived = [];
      this.draw(this.fullDraw);
      this.showEnd();
      for (const f of callbacks) f();
    };
    const slice = (deadline: number) => {
      while (this.at < this.target && performance.now() < deadline) this.take(lab.step(1, this.at + 1 >= this.target));
      return this.at >= this.target;
    };
    const failed = (e: unknown) => this.fail(e);
    try {
      this.work.run(slice, finish, failed);
    } catch (e) {
      failed(e);
    }
  }
}
