// Colour maps of the measures: cool-warm for signed measures (blue < 0 < red), viridis-like
// for magnitudes.
const COOL_WARM = [[0.230, 0.299, 0.754], [0.865, 0.865, 0.865], [0.706, 0.016, 0.150]];
const VIRIDIS = [[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551],
                 [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];

function sample(stops, u) {
  const x = Math.min(Math.max(u, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2);
  const f = x - i;
  const a = stops[i], b = stops[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}

// Colour of value v for a measure {range: [lo, hi], diverging}.
export function colourOf(measure, v) {
  const [lo, hi] = measure.range;
  const u = (v - lo) / (hi - lo || 1);
  return sample(measure.diverging ? COOL_WARM : VIRIDIS, Number.isFinite(u) ? u : 0.5);
}

// The scalar bar: gradient, five ticks, the measure's name and unit.
export function drawScalarBar(canvas, measure) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  g.clearRect(0, 0, w, h);
  g.fillStyle = 'rgba(0,0,0,0.55)';
  g.fillRect(0, 0, w, h);
  const top = 30, bottom = h - 12, x0 = 8, bw = 18;
  for (let y = top; y <= bottom; ++y) {
    const [r, gg, b] = colourOf(measure, measure.range[1] - (y - top) / (bottom - top) * (measure.range[1] - measure.range[0]));
    g.fillStyle = `rgb(${255 * r | 0},${255 * gg | 0},${255 * b | 0})`;
    g.fillRect(x0, y, bw, 1);
  }
  g.fillStyle = '#fff';
  g.font = '11px sans-serif';
  g.fillText(measure.name.replace(/_mm$/, ''), 6, 12);
  g.fillText(`(${measure.unit})`, 6, 24);
  for (let k = 0; k <= 4; ++k) {
    const v = measure.range[1] - k / 4 * (measure.range[1] - measure.range[0]);
    const y = top + k / 4 * (bottom - top);
    g.fillRect(x0 + bw, y, 4, 1);
    g.fillText(v.toFixed(Math.abs(measure.range[1]) < 1 ? 3 : 2), x0 + bw + 7, y + 4);
  }
}
