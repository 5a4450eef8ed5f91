// Figure 3 as a plot: each vertex of one tube at x = its geodesic distance from the root (heat method, docs/method.md §12)
// normalized to [0, 1] over the tube, y = its field value (root 0, tip 1). Points that only rise left to right show
// the field is a monotone function of the distance along the tube; Spearman's rank correlation says how nearly
// (1 = exactly monotone). Pure data plus one draw function over a 2D canvas context.

/** Each tube's values rescaled to [0, 1] over that tube's finite values (NaN stays NaN; a constant tube gives 0). */
export function normalizePerTube(values: Float32Array, vertexTube: Uint32Array): Float32Array {
  const n = Math.min(values.length, vertexTube.length);
  const lo = new Map<number, number>(), hi = new Map<number, number>();
  for (let v = 0; v < n; v++) {
    const x = values[v];
    if (!Number.isFinite(x)) continue;
    const t = vertexTube[v];
    const a = lo.get(t);
    if (a === undefined || x < a) lo.set(t, x);
    const b = hi.get(t);
    if (b === undefined || x > b) hi.set(t, x);
  }
  const out = new Float32Array(values.length).fill(NaN);
  for (let v = 0; v < n; v++) {
    const x = values[v];
    if (!Number.isFinite(x)) continue;
    const t = vertexTube[v];
    const a = lo.get(t)!, span = hi.get(t)! - a;
    out[v] = span > 0 ? (x - a) / span : 0;
  }
  return out;
}

/** Ranks with ties averaged (1-based positions, as Spearman's ρ uses them). */
function ranks(values: Float64Array): Float64Array {
  const order = Array.from(values.keys()).sort((a, b) => values[a] - values[b]);
  const out = new Float64Array(values.length);
  for (let i = 0; i < order.length;) {
    let j = i;
    while (j + 1 < order.length && values[order[j + 1]] === values[order[i]]) j++;
    const rank = (i + j) / 2 + 1;
    for (let k = i; k <= j; k++) out[order[k]] = rank;
    i = j + 1;
  }
  return out;
}

/** Spearman's rank correlation of x and y (NaN for fewer than 2 points or a constant series). */
export function spearman(x: Float64Array, y: Float64Array): number {
  const n = Math.min(x.length, y.length);
  if (n < 2) return NaN;
  const rx = ranks(x.subarray(0, n)), ry = ranks(y.subarray(0, n));
  const mean = (n + 1) / 2;
  let sxy = 0, sxx = 0, syy = 0;
  for (let i = 0; i < n; i++) {
    const a = rx[i] - mean, b = ry[i] - mean;
    sxy += a * b; sxx += a * a; syy += b * b;
  }
  return sxx > 0 && syy > 0 ? sxy / Math.sqrt(sxx * syy) : NaN;
}

export interface FieldDistanceData {
  tube: number;
  /** Normalized geodesic distance and field value per plotted vertex. */
  x: Float64Array;
  y: Float64Array;
  spearman: number;
}

/**
 * The plot for `tube` from per-vertex arrays over the whole clean mesh: `geodesic` already normalized per tube
 * (normalizePerTube), `field` the oriented field. Only vertices of that tube with both values finite are plotted.
 */
export function fieldDistanceData(field: Float32Array, geodesic: Float32Array, vertexTube: Uint32Array, tube: number): FieldDistanceData | null {
  const n = Math.min(field.length, geodesic.length, vertexTube.length);
  const xs: number[] = [], ys: number[] = [];
  for (let v = 0; v < n; v++) {
    if (vertexTube[v] !== tube) continue;
    const g = geodesic[v], f = field[v];
    if (!Number.isFinite(g) || !Number.isFinite(f)) continue;
    xs.push(g); ys.push(f);
  }
  if (xs.length === 0) return null;
  const x = Float64Array.from(xs), y = Float64Array.from(ys);
  return { tube, x, y, spearman: spearman(x, y) };
}

export const FIELD_PLOT_COLORS = { background: '#1f2126', axis: '#4a505b', text: '#8b919c', dot: '#9ad0ff', diagonal: '#5a606b' };

export function drawFieldDistance(ctx: CanvasRenderingContext2D, data: FieldDistanceData, width: number, height: number): void {
  const c = FIELD_PLOT_COLORS;
  ctx.save();
  ctx.fillStyle = c.background;
  ctx.fillRect(0, 0, width, height);
  ctx.font = '10px system-ui, sans-serif';
  const left = 26, right = width - 8, top = 8, bottom = height - 20;
  const px = (x: number): number => left + x * (right - left);
  const py = (y: number): number => bottom - y * (bottom - top);
  ctx.strokeStyle = c.axis;
  ctx.lineWidth = 1;
  ctx.strokeRect(left, top, right - left, bottom - top);
  // The identity, for reference: a field equal to the normalized distance would lie on it.
  ctx.strokeStyle = c.diagonal;
  ctx.setLineDash([3, 3]);
  ctx.beginPath(); ctx.moveTo(px(0), py(0)); ctx.lineTo(px(1), py(1)); ctx.stroke();
  ctx.setLineDash([]);
  ctx.fillStyle = c.dot;
  const d = data.x.length > 5000 ? 1 : 2;
  for (let i = 0; i < data.x.length; i++) ctx.fillRect(px(data.x[i]) - d / 2, py(data.y[i]) - d / 2, d, d);
  ctx.fillStyle = c.text;
  ctx.fillText('geodesic distance (normalized) →', left, height - 6);
  ctx.save();
  ctx.translate(12, bottom);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText('field →', 0, 0);
  ctx.restore();
  ctx.fillText(`Spearman ${Number.isFinite(data.spearman) ? data.spearman.toFixed(4) : '–'}`, left + 4, top + 12);
  ctx.restore();
}
