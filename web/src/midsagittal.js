// The midsagittal panel: where the posed meshes cross the plane y = 0 (model frame, mm),
// drawn in x (anterior, to the right) and z (up), with the coils' traces over the whole
// recording and their current positions.
export const PART_COLOURS = {
  tongue: '#d0454c', maxilla: '#7a8fa6', mandible: '#b08f5a', lower_teeth: '#8c7a50',
  upper_teeth: '#5f7590',
};

// Segments [x0, z0, x1, z1] where the triangles of `positions` (Float32Array, #V×3, model mm)
// and `index` (#F×3) cross y = 0.
export function sliceY0(positions, index) {
  const out = [];
  const p = [0, 0, 0];
  for (let t = 0; t < index.length; t += 3) {
    let n = 0;
    const pts = [];
    for (let e = 0; e < 3; ++e) {
      const a = index[t + e], b = index[t + (e + 1) % 3];
      const ya = positions[3 * a + 1], yb = positions[3 * b + 1];
      if ((ya < 0) !== (yb < 0)) {
        const u = ya / (ya - yb);
        pts.push(positions[3 * a] + u * (positions[3 * b] - positions[3 * a]),
                 positions[3 * a + 2] + u * (positions[3 * b + 2] - positions[3 * a + 2]));
        ++n;
      }
    }
    if (n === 2) out.push(pts);
  }
  void p;
  return out;
}

export class MidsagittalPanel {
  constructor(canvas, bounds) {
    this.canvas = canvas;
    this.bounds = bounds; // {xmin, xmax, zmin, zmax} in mm
    this.stats = { segments: {}, drawn: false };
  }
  resize() {
    const r = this.canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    this.canvas.width = Math.max(100, Math.round(r.width * dpr));
    this.canvas.height = Math.max(100, Math.round(r.height * dpr));
  }
  // contours: [{name, segments}], traces: [{name, kind, points: [[x, z] | null], now: [x, z] | null}]
  draw(contours, traces) {
    const g = this.canvas.getContext('2d');
    const w = this.canvas.width, h = this.canvas.height;
    const b = this.bounds;
    const pad = 24;
    const s = Math.min((w - 2 * pad) / (b.xmax - b.xmin), (h - 2 * pad) / (b.zmax - b.zmin));
    const ox = (w - s * (b.xmax - b.xmin)) / 2, oz = (h - s * (b.zmax - b.zmin)) / 2;
    const X = (x) => ox + (x - b.xmin) * s;
    const Z = (z) => h - oz - (z - b.zmin) * s;
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    // 10 mm grid.
    g.strokeStyle = '#eee';
    g.lineWidth = 1;
    g.beginPath();
    for (let x = Math.ceil(b.xmin / 10) * 10; x <= b.xmax; x += 10) { g.moveTo(X(x), Z(b.zmin)); g.lineTo(X(x), Z(b.zmax)); }
    for (let z = Math.ceil(b.zmin / 10) * 10; z <= b.zmax; z += 10) { g.moveTo(X(b.xmin), Z(z)); g.lineTo(X(b.xmax), Z(z)); }
    g.stroke();
    g.fillStyle = '#888';
    g.font = `${Math.round(11 * (window.devicePixelRatio || 1))}px sans-serif`;
    g.fillText('midsagittal (y = 0), 10 mm grid, anterior →', 6, h - 6);
    this.stats.segments = {};
    g.lineWidth = 2 * (window.devicePixelRatio || 1);
    for (const c of contours) {
      g.strokeStyle = PART_COLOURS[c.name] || '#444';
      g.beginPath();
      for (const [x0, z0, x1, z1] of c.segments) { g.moveTo(X(x0), Z(z0)); g.lineTo(X(x1), Z(z1)); }
      g.stroke();
      this.stats.segments[c.name] = c.segments.length;
    }
    g.lineWidth = 1;
    for (const tr of traces) {
      g.strokeStyle = tr.kind === 'coil' ? 'rgba(230,130,20,0.55)' : 'rgba(40,150,60,0.55)';
      g.beginPath();
      let pen = false;
      for (const q of tr.points) {
        if (!q) { pen = false; continue; }
        if (pen) g.lineTo(X(q[0]), Z(q[1])); else g.moveTo(X(q[0]), Z(q[1]));
        pen = true;
      }
      g.stroke();
      if (tr.now) {
        g.fillStyle = tr.kind === 'coil' ? '#e68214' : '#28963c';
        g.beginPath();
        g.arc(X(tr.now[0]), Z(tr.now[1]), 3.5 * (window.devicePixelRatio || 1), 0, 2 * Math.PI);
        g.fill();
      }
    }
    this.stats.drawn = true;
  }
}
