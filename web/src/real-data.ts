// <ekf-real-data>: the UTIAS MRCLAM run, replayed in the browser by the Rust
// filter from the compact export, with the motion-capture ground truth drawn beside the
// estimate and dead reckoning. Known correspondences (barcode → landmark) or unknown
// (barcodes hidden, the other robots left in as real clutter).
//
// Attributes: REAL_DATA in attributes.ts. The export, the page's largest file, is fetched only when the
// widget comes near the viewport; a missing or damaged one is explained over the map.
import { initRuns, type Runs } from './wasm';
import type { UtiasReplay, UtiasSnapshot, UtiasSummary } from '../../pkg/runs/ekf_slam_runs.js';
import { REAL_DATA, stopsOf, type AttributeValue } from './attributes';
import { FaultError, errorMessage, fetchFile } from './faults';
import { h, choice, legend, metres, reducedMotion } from './ui';
import { Widget, defineElement } from './widget';
import type { RealDataRuns, RealDataSettings } from './api-types';
import { css, sizeCss, sizeOf } from './theme';
import { Chunked } from './chunked';
import { Transport } from './transport';
import { mapView, ellipsePath, robot, strokeTrail, ELLIPSE_PROBABILITY } from './draw';

/** How near the viewport the widget must come before it fetches the export: about a
 * screen's scroll ahead, so the run is there when the reader arrives. */
const NEAR = '800px 0px';

/** The export beside this module (the bundle's `data/` folder, the package's
 * `widgets/data/`); under Vite's dev server, where this module is web/src/real-data.ts,
 * the copy in web/public/ that the server serves at its root. */
const defaultSrc = (): string =>
  import.meta.env.DEV
    ? new URL('/data/utias-compact.json', location.href).href
    : new URL(/* @vite-ignore */ './data/utias-compact.json', import.meta.url).href;


/** The export did not arrive. */
const missing = (src: string, detail: string, cause?: unknown) =>
  new FaultError(
    {
      kind: 'data',
      what: 'The recorded run could not be loaded.',
      todo: 'Reload the page. If this keeps happening, tell the page’s author that the file is missing (the widget’s `src`).',
      detail: `${src}: ${detail}`,
    },
    cause,
  );

export class EkfRealData extends Widget<RealDataRuns> {
  static spec = REAL_DATA;
  protected managesLoading = true;

  /** The package's runs module (the replay is there), loaded with the export. */
  private runsModule!: Runs;
  private replay: UtiasReplay | null = null;
  private snap: UtiasSnapshot | null = null;
  private truth: { x: number[]; y: number[] } = { x: [], y: [] };
  private marks: { subject: number; x: number; y: number }[] = [];
  private est: { x: number[]; y: number[] } = { x: [], y: [] };
  private dr: { x: number[]; y: number[] } = { x: [], y: [] };
  private lastSummary = 0;
  private clock = 0;
  /** The URL of the export loaded (or loading); a newer load makes an older one stale. */
  private loading: string | null = null;
  private wired = false;
  private near: IntersectionObserver | null = null;
  private wantsNear = false;

  private readonly transport = this.bind(
    new Transport(this, {
      step: false,
      jump: { label: '+60 s' },
      speed: { stops: stopsOf(REAL_DATA, 'speed'), value: 30 },
    }),
  );
  private readonly work = this.bind(new Chunked((busy) => this.busy(busy)));

  private ui = {
    end: h('button', { type: 'button' }, 'Run to the end'),
    mode: choice(['known', 'known (barcodes)'], ['unknown', 'unknown (robots as clutter)']),
    map: h('canvas', { class: 'view', role: 'img', 'aria-label': 'map: ground truth, estimate and dead reckoning' }),
    status: this.status(h('p', { class: 'note pending' })),
    readouts: h('div', { class: 'readouts' }),
  };

  protected css(): string {
    return `${sizeCss('map')}
      .pending { position: absolute; inset: 0; display: flex; align-items: center; justify-content: center; margin: 0; }
      .pending:empty { display: none; }`;
  }

  /** Every control of the widget. */
  private get controls(): (HTMLButtonElement | HTMLInputElement | HTMLSelectElement)[] {
    const t = this.transport;
    return [t.play, t.jump, t.speed.input, t.reset, this.ui.end, this.ui.mode];
  }

  protected async start(): Promise<void> {
    const u = this.ui;
    this.transport.setRate(this.num('speed'));
    u.mode.value = this.text('mode');
    this.box.append(
      this.heading('Real data — UTIAS MRCLAM, robot 1'),
      h('div', { class: 'controls' }, ...this.transport.controls([u.end], [h('label', {}, 'Correspondences', u.mode)])),
      this.stage(u.map, u.status),
      mapLegend(),
      u.readouts,
      h(
        'p',
        { class: 'note' },
        'The filter runs over the recorded odometry commands and camera readings in time order; the ground truth is the motion-capture system, never read by the filter. Scores are against the truth at the filter’s instants so far.',
      ),
    );
    // Nothing works before the run is loaded.
    for (const c of this.controls) c.disabled = true;
    u.status.textContent = 'The recorded run loads when this widget comes into view.';
    this.loaded('deferred');
    this.transport.wire({
      frame: (seconds) => this.tick(seconds),
      jump: () => this.advanceTo(this.clock + 60),
      reset: () => this.reset(),
      playing: (p) => this.playing(p),
    });
    u.end.addEventListener('click', () => this.advanceTo(Infinity));
    u.mode.addEventListener('change', () => this.reset());
    this.wired = true;
    this.onResize(() => this.draw(true));
    // The export is the page's largest file: fetched only when the widget comes near the
    // viewport (at once when the page opens scrolled to it).
    this.watchNear();
  }

  /** Observes the widget until it comes within NEAR of the viewport, then loads `src`. */
  private watchNear(): void {
    this.wantsNear = true;
    if (typeof IntersectionObserver !== 'function') return void this.load();
    this.near?.disconnect();
    this.near = new IntersectionObserver(
      (entries) => {
        if (!entries.some((e) => e.isIntersecting)) return;
        this.stopWatching();
        void this.load();
      },
      { rootMargin: NEAR },
    );
    if (this.isConnected) this.near.observe(this);
  }

  private stopWatching(): void {
    this.wantsNear = false;
    this.near?.disconnect();
    this.near = null;
  }

  connectedCallback(): void {
    super.connectedCallback();
    if (this.wantsNear && this.near) this.near.observe(this);
  }

  protected suspend(): void {
    this.near?.disconnect();
    this.work.cancel();
    this.runStop('replay', 'the element left the page');
  }

  protected halt(): void {
    this.transport.stop();
    this.work.cancel();
  }

  protected themeChanged(): void {
    this.draw(true);
  }

  protected inUse(name: string): AttributeValue | undefined {
    if (name === 'mode') return this.ui.mode.value;
    if (name === 'speed') return this.transport.rate;
    return undefined;
  }

  protected settings(): RealDataSettings {
    return { mode: this.ui.mode.value as RealDataSettings['mode'], src: this.text('src') || defaultSrc() };
  }

  /** Seconds of the recorded run replayed so far. */
  get time(): number {
    return this.clock;
  }

  /** Fetches the export named by `src` (or the default) and starts the replay. */
  private async load(): Promise<void> {
    const src = this.text('src') || defaultSrc();
    this.loading = src;
    const stale = () => this.loading !== src;
    // Another run is being loaded: a fault shown for the last one is no longer what is
    // happening, and nothing works until this one is in.
    this.clearFault();
    for (const c of this.controls) c.disabled = true;
    this.loaded('loading');
    this.setData({ src });
    this.ui.status.textContent = 'loading the recorded run…';
    // The replay's module (the package's runs module) is fetched beside the export, so
    // neither waits for the other; a module that does not load is reported first (nothing
    // works without it), then an export that does not.
    const runs = initRuns();
    const exported = this.fetchExport(src);
    exported.catch(() => {});
    let bytes: Uint8Array;
    try {
      this.runsModule = await runs;
      bytes = await exported;
      if (stale()) return;
      const replay = this.parse(bytes, src);
      this.replay?.free();
      this.replay = replay;
    } catch (e) {
      if (!stale()) this.fail(e);
      return;
    }
    this.clearFault();
    this.ui.status.textContent = '';
    for (const c of this.controls) c.disabled = false;
    this.reset();
    this.loaded('ready');
    if (this.flag('autoplay') && !reducedMotion()) this.transport.setPlaying(true);
  }

  /** The export's bytes; a request that fails, or an answer that is not the file, is a
   * `data` fault naming `src`. */
  private async fetchExport(src: string): Promise<Uint8Array> {
    const res = await fetchFile(src, (detail, cause) => missing(src, detail, cause));
    return new Uint8Array(await res.arrayBuffer());
  }

  /** The replay of an export's bytes; a file that is not the export is a `data` fault. */
  private parse(bytes: Uint8Array, src: string): UtiasReplay {
    try {
      return new this.runsModule.UtiasReplay(bytes, this.ui.mode.value);
    } catch (e) {
      throw new FaultError(
        {
          kind: 'data',
          what: 'The recorded run’s file is damaged, so it cannot be replayed.',
          todo: 'Reload the page. If this keeps happening, tell the page’s author that the file needs replacing (the widget’s `src`).',
          detail: `${src}: ${errorMessage(e)}`,
        },
        e,
      );
    }
  }

  protected settingChanged(name: string): void {
    if (!this.wired) return;
    if (name === 'speed') this.transport.setRate(this.num('speed'));
    else if (name === 'autoplay') {
      if (!this.replay) return;
      if (this.flag('autoplay') && !reducedMotion()) this.transport.setPlaying(true);
      else if (!this.flag('autoplay')) this.transport.setPlaying(false);
    } else if (name === 'mode') {
      this.ui.mode.value = this.text('mode');
      if (this.replay) this.reset();
    } else if (name === 'src') {
      // Another run: loaded now if the first one was, otherwise when the widget comes near.
      this.halt();
      if (this.loading !== null) void this.load();
    }
  }

  private busy(busy: boolean): void {
    this.toggleAttribute('data-busy', busy);
    this.transport.jump.disabled = busy;
    this.ui.end.disabled = busy;
  }

  private reset(): void {
    if (!this.replay) return;
    this.transport.stop();
    this.work.cancel();
    this.runStop('replay', 'the replay was reset');
    const mode = this.ui.mode.value;
    this.replay.reset(mode);
    this.setData({ mode });
    const path = this.replay.truthPath();
    this.truth = { x: [], y: [] };
    for (let i = 0; i + 3 < path.length; i += 4) {
      this.truth.x.push(path[i + 1]);
      this.truth.y.push(path[i + 2]);
    }
    const lt = this.replay.landmarkTruth();
    this.marks = [];
    for (let i = 0; i + 2 < lt.length; i += 3) this.marks.push({ subject: lt[i], x: lt[i + 1], y: lt[i + 2] });
    this.est = { x: [], y: [] };
    this.dr = { x: [], y: [] };
    this.clock = 0;
    this.record(this.replay.snapshot());
    this.draw(true);
  }

  private record(s: UtiasSnapshot): void {
    this.snap = s;
    this.est.x.push(s.estimatedPose[0]);
    this.est.y.push(s.estimatedPose[1]);
    this.dr.x.push(s.deadReckoning[0]);
    this.dr.y.push(s.deadReckoning[1]);
  }

  private tick(seconds: number): boolean {
    if (!this.work.busy) this.advanceTo(this.clock + seconds, false);
    return !this.snap?.done;
  }

  /** Replays up to run time t in half-second slices (each slice adds a trail point), in
   * slices of main-thread time so the page keeps drawing. `clock` is the time played to,
   * which runs on through stretches without events. */
  private advanceTo(t: number, full = true): void {
    const replay = this.replay;
    if (!replay) return;
    const end = Math.min(t, replay.duration);
    // The first advance after a reset starts the run: a replay to the end of the recording.
    if (!this.snap?.done && !this.isRunning('replay')) this.runStart('replay');
    const slice = (deadline: number) => {
      let s = this.snap!;
      while (!s.done && this.clock < end && performance.now() < deadline) {
        this.clock = Math.min(end, this.clock + 0.5);
        s = replay.runUntil(this.clock);
        this.record(s);
      }
      // The last events can sit past `duration` (the identified sensor delays shift
      // them): at the end of the run consume whatever is left.
      if (!s.done && this.clock >= replay.duration) {
        s = replay.runUntil(Number.MAX_VALUE);
        this.record(s);
      }
      if (s.done) this.clock = replay.duration;
      return s.done || this.clock >= end;
    };
    const wasDone = this.snap?.done ?? false;
    const finish = () => {
      this.draw(full);
      this.runProgress('replay', Math.min(0.99, this.clock / replay.duration));
      if (this.snap?.done && !wasDone) {
        this.transport.stop();
        const m = replay.summary();
        this.runDone('replay', m);
        this.announce(
          `Replay complete: ${this.clock.toFixed(0)} s of the run; pose RMSE ${metres(m.poseRmseM)}, dead reckoning ${metres(m.deadReckoningRmseM)}.`,
        );
      }
    };
    const failed = (e: unknown) => this.fail(e, { run: 'replay' });
    try {
      this.work.run(slice, finish, failed);
    } catch (e) {
      failed(e);
    }
  }

  private draw(full: boolean): void {
    const s = this.snap;
    if (!s || !this.replay) return;
    const c = this.ui.map;
    const fixed = sizeOf(this, 'map');
    const { ctx, v } = mapView(c, bounds(this.truth, this.marks), fixed ?? 200, fixed ?? 520);
    const th = this.theme;

    strokeTrail(ctx, v, this.truth, th.c('truth', 0.28));
    strokeTrail(ctx, v, this.dr, th.c('corr', 0.6), 1, [4, 3]);
    strokeTrail(ctx, v, this.est, th.c('est', 0.75), 1.3);

    ctx.fillStyle = th.c('truth');
    ctx.font = '10px system-ui, sans-serif';
    for (const m of this.marks) {
      ctx.fillRect(v.x(m.x) - 3.5, v.y(m.y) - 3.5, 7, 7);
      ctx.fillText(String(m.subject), v.x(m.x) + 5, v.y(m.y) - 5);
    }
    const k = this.runsModule.chi2Quantile(2, ELLIPSE_PROBABILITY);
    for (const m of s.landmarks) {
      const [a, b, cc] = m.covariance;
      const robotBorn = m.identity?.robot === true;
      ellipsePath(ctx, v, m.x, m.y, a, b, cc, k);
      ctx.fillStyle = robotBorn ? th.c('warn', 0.15) : th.c('est', 0.12);
      ctx.fill();
      ctx.strokeStyle = th.c(robotBorn ? 'warn' : 'est');
      ctx.lineWidth = 1.2;
      ctx.stroke();
    }
    const P = s.poseCovariance;
    ellipsePath(ctx, v, s.estimatedPose[0], s.estimatedPose[1], P[0], P[1], P[3], k);
    ctx.strokeStyle = th.c('est');
    ctx.stroke();
    if (s.truePose) robot(ctx, v, s.truePose[0], s.truePose[1], s.truePose[2], th.c('truth'), true);
    robot(ctx, v, s.deadReckoning[0], s.deadReckoning[1], s.deadReckoning[2], th.c('corr'), false);
    robot(ctx, v, s.estimatedPose[0], s.estimatedPose[1], s.estimatedPose[2], th.c('est'), false);

    // The scores walk the whole history: refresh them at 4 Hz while playing.
    const now = performance.now();
    if (full || now - this.lastSummary > 250) {
      this.lastSummary = now;
      this.readouts(s, this.replay.summary());
    }
  }

  private readouts(s: UtiasSnapshot, m: UtiasSummary): void {
    this.setData({
      t: this.clock,
      done: s.done,
      'pose-rmse': m.poseRmseM,
      'dead-reckoning-rmse': m.deadReckoningRmseM,
      'landmark-rmse': m.landmarkRmseM,
      landmarks: s.landmarks.length,
    });
    // Precision and recall are ratios of matches: empty (not 0 %) before the first frame,
    // and precision before there is a landmark to match.
    const pct = (f: number, known: boolean) => (known && Number.isFinite(f) ? `${(100 * f).toFixed(1)}%` : '—');
    const unknown = this.ui.mode.value === 'unknown';
    // Before the first scored instant the scores are empty, not zero.
    const score = (v: number) => (m.instants > 0 ? metres(v) : '—');
    this.ui.readouts.replaceChildren(
      h('div', {}, 't ', h('b', {}, `${this.clock.toFixed(0)} s`), ` of ${this.replay!.duration.toFixed(0)} s`),
      h('div', {}, 'landmarks ', h('b', {}, String(s.landmarks.length))),
      h('div', {}, 'pose RMSE ', h('b', {}, score(m.poseRmseM))),
      h('div', {}, 'dead reckoning RMSE ', h('b', {}, score(m.deadReckoningRmseM))),
      h('div', {}, 'landmark RMSE ', h('b', {}, score(m.landmarkRmseM))),
      h('div', {}, 'mean NEES ', h('b', {}, m.instants > 0 && Number.isFinite(m.meanNees) ? m.meanNees.toFixed(1) : '—')),
      ...(unknown
        ? [
            h('div', {}, 'precision ', h('b', {}, pct(m.precision, m.frames > 0 && m.landmarksInFilter > 0))),
            h('div', {}, 'recall ', h('b', {}, pct(m.recall, m.frames > 0))),
            h('div', {}, 'robot-born landmarks alive ', h('b', {}, String(m.robotLandmarksSurviving))),
          ]
        : []),
    );
  }
}

function bounds(path: { x: number[]; y: number[] }, marks: { x: number; y: number }[]) {
  const xs = [...path.x, ...marks.map((m) => m.x)];
  const ys = [...path.y, ...marks.map((m) => m.y)];
  if (!xs.length) return { xmin: -1, xmax: 1, ymin: -1, ymax: 1 };
  const m = 0.4;
  return { xmin: Math.min(...xs) - m, xmax: Math.max(...xs) + m, ymin: Math.min(...ys) - m, ymax: Math.max(...ys) + m };
}

function mapLegend(): HTMLElement {
  return legend(
    [css('truth'), 'motion capture (robot ▲, landmarks ■)'],
    [css('est'), 'EKF-SLAM estimate'],
    [css('corr'), 'dead reckoning'],
    [css('warn'), 'landmark born from a robot'],
  );
}

defineElement(EkfRealData);
