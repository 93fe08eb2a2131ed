// The base of the two widgets that step a seeded lab frame by frame (the loop lab and the
// poisoned web): the transport controls (play/pause, step, +100, speed, seed, reset), the
// animation ticker, and advancing the lab up to its last step with the map read only for
// the frame that is drawn.
import { Widget, Ticker, h, slider, stepTo } from './ui';

/** What a stepped lab view offers: `step(k, withMap)` advances k frames and returns the last. */
export interface SteppedLab<F> {
  step(k: number, withMap: boolean): F;
  free(): void;
  readonly world: { stepsPerLap: number };
}

export abstract class SteppedLabWidget<L extends SteppedLab<F>, F extends { step: number }> extends Widget {
  protected lab: L | null = null;
  protected frame: F | null = null;
  protected ticker!: Ticker;

  protected transport = {
    play: h('button', { type: 'button', 'aria-pressed': 'false' }, 'Play'),
    step: h('button', { type: 'button' }, 'Step'),
    jump: h('button', { type: 'button', title: 'advance 100 steps at once' }, '+100 steps'),
    reset: h('button', { type: 'button' }, 'Reset'),
    seed: h('input', { type: 'number', min: 0, max: 4294967295, step: 1, value: 1, 'aria-label': 'seed' }),
    speed: slider('Speed', { min: 1, max: 20, step: 1, value: 2, format: (v) => `${v}×` }),
  };

  /** Laps when the element has no `laps` attribute. */
  protected abstract readonly defaultLaps: number;
  /** Rebuilds the lab from the controls and replays it silently to `toStep`. */
  protected abstract reset(toStep: number): void;
  /** Takes one frame into the widget's trails and logs. */
  protected abstract record(f: F): void;
  /** Redraws; `full` also redraws what is costly and changes slowly. */
  protected abstract draw(full: boolean): void;

  /** The transport's elements in display order, then the seed label and reset. */
  protected transportControls(): HTMLElement[] {
    const t = this.transport;
    return [t.play, t.step, t.jump, t.speed.wrap, h('label', {}, 'Seed', t.seed), t.reset];
  }

  /** The lab's seed as the seed field holds it. */
  protected get seed(): number {
    return Math.trunc(Number(this.transport.seed.value)) >>> 0;
  }

  /** Seed and speed from the element's attributes. */
  protected readTransportAttributes(): void {
    const t = this.transport;
    t.seed.value = String(this.num('seed', 1, 0, 4294967295));
    t.speed.input.value = String(this.num('speed', 2, 1, 20));
    t.speed.input.dispatchEvent(new Event('input'));
  }

  /** Starts the ticker and connects the transport's controls. */
  protected wireTransport(): void {
    const t = this.transport;
    this.ticker = new Ticker(this, () => this.tick(), (p) => {
      t.play.textContent = p ? 'Pause' : 'Play';
      t.play.setAttribute('aria-pressed', String(p));
      this.setAttribute('data-playing', String(p));
    });
    t.play.addEventListener('click', () => this.ticker.set(!this.ticker.isPlaying));
    t.step.addEventListener('click', () => this.advance(1));
    t.jump.addEventListener('click', () => this.advance(100));
    t.reset.addEventListener('click', () => this.reset(0));
    t.seed.addEventListener('change', () => this.reset(0));
  }

  protected suspend(): void {
    this.ticker?.stop();
  }

  protected get maxSteps(): number {
    return Math.round(this.num('laps', this.defaultLaps, 1, 20) * (this.lab?.world.stepsPerLap ?? 500));
  }

  private tick(): boolean {
    this.advance(Number(this.transport.speed.input.value));
    return (this.frame?.step ?? 0) < this.maxSteps;
  }

  /** Advances k frames (not past the last step); a lab error stops the widget with its message. */
  protected advance(k: number): void {
    const lab = this.lab;
    if (!lab) return;
    const end = Math.min(this.maxSteps, (this.frame?.step ?? 0) + k);
    try {
      stepTo(() => this.frame?.step ?? 0, end, (withMap) => lab.step(1, withMap), (f) => this.record(f));
    } catch (e) {
      this.ticker?.stop();
      this.fail(e);
      return;
    }
    this.draw(k > 1 || !this.ticker.isPlaying);
  }
}
