// Canvas drawing for the map views and the correlation heatmap. Geometry only: every
// number drawn (means, covariances, correlations) comes from the Rust filter.
import type { Pose } from './labs';
import type { Theme } from './theme';

/** The probability of every covariance ellipse the widgets draw: a 2-D Gaussian's ellipse
 * {d : dᵀ Σ⁻¹ d ≤ k} holds it for k = the package's `chi2Quantile(2, ELLIPSE_PROBABILITY)`,
 * which each widget passes to `ellipsePath` and `poseMarks`. */
export const ELLIPSE_PROBABILITY = 0.95;

/** Sizes a canvas's backing store to its CSS box times the device pixel ratio and
 * returns a context whose units are CSS pixels. */
export function fitCanvas(canvas: HTMLCanvasElement, cssHeight: number): CanvasRenderingContext2D {
  const dpr = Math.min(2, globalThis.devicePixelRatio || 1);
  const w = Math.max(1, canvas.clientWidth || canvas.parentElement?.clientWidth || 300);
  canvas.style.height = `${cssHeight}px`;
  const bw = Math.round(w * dpr);
  const bh = Math.round(cssHeight * dpr);
  if (canvas.width !== bw || canvas.height !== bh) {
    canvas.width = bw;
    canvas.height = bh;
  }
  const ctx = canvas.getContext('2d')!;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

/** World (metres, y up) → canvas (CSS px, y down), fitted to a bounding box. */
export class Viewport {
  readonly scale: number;
  private readonly ox: number;
  private readonly oy: number;

  constructor(
    box: { xmin: number; xmax: number; ymin: number; ymax: number },
    readonly width: number,
    readonly height: number,
    pad = 12,
  ) {
    const sx = (width - 2 * pad) / (box.xmax - box.xmin);
    const sy = (height - 2 * pad) / (box.ymax - box.ymin);
    this.scale = Math.min(sx, sy);
    this.ox = width / 2 - ((box.xmin + box.xmax) / 2) * this.scale;
    this.oy = height / 2 + ((box.ymin + box.ymax) / 2) * this.scale;
  }

  x(wx: number): number {
    return this.ox + wx * this.scale;
  }

  y(wy: number): number {
    return this.oy - wy * this.scale;
  }

  /** Canvas height that fits the box at the given width with the same padding. */
  static heightFor(box: { xmin: number; xmax: number; ymin: number; ymax: number }, width: number, pad = 12): number {
    return Math.round(((box.ymax - box.ymin) / (box.xmax - box.xmin)) * (width - 2 * pad) + 2 * pad);
  }
}

/** A cleared map canvas fitted to a world box: its height follows the box's aspect at the
 * canvas's width, clamped to [minHeight, maxHeight] CSS px. */
export function mapView(
  canvas: HTMLCanvasElement,
  box: { xmin: number; xmax: number; ymin: number; ymax: number },
  minHeight: number,
  maxHeight: number,
): { ctx: CanvasRenderingContext2D; v: Viewport } {
  const width = canvas.clientWidth || 320;
  const height = Math.min(maxHeight, Math.max(minHeight, Viewport.heightFor(box, width)));
  const ctx = fitCanvas(canvas, height);
  ctx.clearRect(0, 0, width, height);
  return { ctx, v: new Viewport(box, width, height) };
}

/** The lap the robot drives, a closed polyline [[x, y], …], as a wide faint band under
 * everything else. */
export function strokeLap(ctx: CanvasRenderingContext2D, v: Viewport, lap: readonly [number, number][], t: Theme): void {
  ctx.lineWidth = 6;
  ctx.strokeStyle = t.c('truth', 0.06);
  ctx.beginPath();
  lap.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(v.x(x), v.y(y)) : ctx.lineTo(v.x(x), v.y(y))));
  ctx.stroke();
}

/** A trail: the polyline through `t`, stroked in `colour`, `width` px wide, dashed by `dash`. */
export function strokeTrail(
  ctx: CanvasRenderingContext2D,
  v: Viewport,
  t: { x: number[]; y: number[] },
  colour: string,
  width = 1,
  dash: number[] = [],
): void {
  ctx.setLineDash(dash);
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  polyline(ctx, v, t.x, t.y);
  ctx.stroke();
  ctx.setLineDash([]);
}

/** The estimate's pose ellipse {d : dᵀ Σ⁻¹ d ≤ k} (Σ the x, y block of Σxx, row-major
 * 3×3), filled with `fill` when given, then the true robot (filled) and the estimated one
 * (outlined). */
export function poseMarks(
  ctx: CanvasRenderingContext2D,
  v: Viewport,
  f: { truth: Pose; pose: Pose; poseCov: ArrayLike<number> },
  k: number,
  t: Theme,
  fill?: string,
): void {
  const P = f.poseCov;
  ellipsePath(ctx, v, f.pose.x, f.pose.y, P[0], P[1], P[4], k);
  if (fill) {
    ctx.fillStyle = fill;
    ctx.fill();
  }
  ctx.strokeStyle = t.c('est');
  ctx.lineWidth = 1.5;
  ctx.stroke();
  robot(ctx, v, f.truth.x, f.truth.y, f.truth.theta, t.c('truth'), true);
  robot(ctx, v, f.pose.x, f.pose.y, f.pose.theta, t.c('est'), false);
}

/** The ellipse {d : dᵀ Σ⁻¹ d ≤ k} of a 2×2 covariance [[a, b], [b, c]]. */
export function ellipsePath(
  ctx: CanvasRenderingContext2D,
  v: Viewport,
  cx: number,
  cy: number,
  a: number,
  b: number,
  c: number,
  k: number,
): void {
  // Eigen-decomposition of the symmetric 2×2: semi-axes √(kλ), rotation of the major axis.
  const tr = (a + c) / 2;
  const disc = Math.sqrt(Math.max(0, ((a - c) / 2) ** 2 + b * b));
  const l1 = Math.max(0, tr + disc);
  const l2 = Math.max(0, tr - disc);
  // Major axis direction of [[a, b], [b, c]].
  const rot = 0.5 * Math.atan2(2 * b, a - c);
  const r1 = Math.sqrt(k * l1) * v.scale;
  const r2 = Math.sqrt(k * l2) * v.scale;
  ctx.beginPath();
  // Canvas y points down, so the world rotation is negated.
  ctx.ellipse(v.x(cx), v.y(cy), Math.max(r1, 0.5), Math.max(r2, 0.5), -rot, 0, 2 * Math.PI);
}

/** A robot drawn as a triangle pointing along its heading. */
export function robot(
  ctx: CanvasRenderingContext2D,
  v: Viewport,
  x: number,
  y: number,
  theta: number,
  colour: string,
  filled: boolean,
  size = 9,
): void {
  const px = v.x(x);
  const py = v.y(y);
  const c = Math.cos(-theta);
  const s = Math.sin(-theta);
  const pts: [number, number][] = [
    [size, 0],
    [-size * 0.6, size * 0.55],
    [-size * 0.6, -size * 0.55],
  ];
  ctx.beginPath();
  pts.forEach(([dx, dy], i) => {
    const X = px + c * dx - s * dy;
    const Y = py + s * dx + c * dy;
    if (i === 0) ctx.moveTo(X, Y);
    else ctx.lineTo(X, Y);
  });
  ctx.closePath();
  ctx.lineWidth = 1.5;
  if (filled) {
    ctx.fillStyle = colour;
    ctx.fill();
  } else {
    ctx.strokeStyle = colour;
    ctx.stroke();
  }
}

export function polyline(ctx: CanvasRenderingContext2D, v: Viewport, xs: number[], ys: number[]): void {
  ctx.beginPath();
  for (let i = 0; i < xs.length; i++) {
    if (i === 0) ctx.moveTo(v.x(xs[i]), v.y(ys[i]));
    else ctx.lineTo(v.x(xs[i]), v.y(ys[i]));
  }
}

/** Diverging colour scale for a correlation in [−1, 1], in the theme's colours: anti
 * (−1) – heat-mid (0) – corr (+1). */
export function diverging(r: number, theme: Theme): [number, number, number] {
  const t = Math.max(-1, Math.min(1, Number.isFinite(r) ? r : 0));
  const mid = theme.rgbOf('heat-mid');
  const end = theme.rgbOf(t < 0 ? 'anti' : 'corr');
  const u = Math.abs(t);
  return [0, 1, 2].map((i) => Math.round(mid[i] + (end[i] - mid[i]) * u)) as [number, number, number];
}

/**
 * Draws a dim×dim row-major correlation matrix as a heatmap filling the canvas, with
 * lines at the pose | landmark block boundaries (after row 3, then every 2 rows). With
 * `blocks` (one name per landmark block, in the state's order) the blocks are labelled
 * along the top and the left, "pose" first, in a gutter of `HEATMAP_GUTTER` px (a name
 * is left out where its block is too narrow for it); returns the matrix's left offset.
 */
export function heatmap(canvas: HTMLCanvasElement, corr: ArrayLike<number>, dim: number, theme: Theme, blocks?: readonly string[]): number {
  const width = Math.max(1, canvas.clientWidth || 240);
  const gutter = blocks ? HEATMAP_GUTTER : 0;
  const size = Math.max(1, width - gutter);
  const ctx = fitCanvas(canvas, size + gutter);
  ctx.clearRect(0, 0, width, size + gutter);
  if (dim === 0) return gutter;
  const img = new ImageData(dim, dim);
  for (let i = 0; i < dim * dim; i++) {
    const [r, g, b] = diverging(corr[i], theme);
    img.data[4 * i] = r;
    img.data[4 * i + 1] = g;
    img.data[4 * i + 2] = b;
    img.data[4 * i + 3] = 255;
  }
  const off = new OffscreenCanvas(dim, dim);
  off.getContext('2d')!.putImageData(img, 0, 0);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(off, gutter, gutter, size, size);
  const cell = size / dim;
  ctx.strokeStyle = theme.c('fg', 0.55);
  for (let b = 3; b < dim; b += 2) {
    ctx.lineWidth = b === 3 ? 2 : 0.5;
    if (b !== 3 && cell < 3) continue;
    ctx.beginPath();
    ctx.moveTo(gutter + b * cell, gutter);
    ctx.lineTo(gutter + b * cell, gutter + size);
    ctx.moveTo(gutter, gutter + b * cell);
    ctx.lineTo(gutter + size, gutter + b * cell);
    ctx.stroke();
  }
  if (blocks) {
    ctx.fillStyle = theme.c('line');
    ctx.font = '10px system-ui, sans-serif';
    ctx.textBaseline = 'middle';
    const names = ['pose', ...blocks];
    names.forEach((name, k) => {
      const from = k === 0 ? 0 : 3 + 2 * (k - 1);
      const rows = k === 0 ? 3 : 2;
      const span = rows * cell;
      const mid = gutter + (from + rows / 2) * cell;
      // The pose block shortens its name before it gives up on it; a landmark's is a number.
      const label = ctx.measureText(name).width <= span - 2 ? name : k === 0 ? 'p' : '';
      if (!label || ctx.measureText(label).width > span - 1) return;
      // Along the top: centred over the block's columns.
      ctx.textAlign = 'center';
      ctx.fillText(label, mid, gutter / 2);
      // Down the left: centred on the block's rows, turned when the gutter is too narrow.
      ctx.save();
      ctx.translate(gutter / 2, mid);
      if (ctx.measureText(label).width > gutter - 2) ctx.rotate(-Math.PI / 2);
      ctx.fillText(label, 0, 0);
      ctx.restore();
    });
  }
  return gutter;
}

/** Width of the heatmap's label gutter, CSS px. */
export const HEATMAP_GUTTER = 16;

/** A horizontal colour bar for the heatmap's scale. */
export function colourBar(canvas: HTMLCanvasElement, theme: Theme): void {
  const w = Math.max(1, canvas.clientWidth || 200);
  const ctx = fitCanvas(canvas, 10);
  for (let x = 0; x < w; x++) {
    const [r, g, b] = diverging((x / (w - 1)) * 2 - 1, theme);
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(x, 0, 1, 10);
  }
}
