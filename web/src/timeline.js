// The timeline: the waveform, one row per segmentation tier, the playhead. Clicking or
// dragging on the waveform scrubs; clicking a segment loops it (clicking it again stops).
export class Timeline {
  constructor(canvas, site, range, callbacks) {
    this.canvas = canvas;
    this.range = range; // [t0, t1] seconds, recording clock
    this.tiers = site.segmentation ? site.segmentation.tiers : [];
    this.peaks = null;  // [min, max] per pixel column
    this.noAudio = !site.audio;
    this.cb = callbacks; // {seek(t), loop(segment | null)}
    this.loop = null;
    this.time = range[0];
    this.boxes = []; // hit boxes of segments {tier, index, x0, x1, y0, y1}
    let dragging = false;
    const at = (e) => {
      const r = canvas.getBoundingClientRect();
      return { x: (e.clientX - r.left) * canvas.width / r.width, y: (e.clientY - r.top) * canvas.height / r.height };
    };
    canvas.addEventListener('mousedown', (e) => {
      const p = at(e);
      const box = this.boxes.find((b) => p.x >= b.x0 && p.x < b.x1 && p.y >= b.y0 && p.y < b.y1);
      if (box) { this.cb.loop(box.segment); return; }
      dragging = true;
      this.cb.seek(this.timeAt(p.x));
    });
    window.addEventListener('mousemove', (e) => { if (dragging) this.cb.seek(this.timeAt(at(e).x)); });
    window.addEventListener('mouseup', () => { dragging = false; });
  }
  get waveHeight() { return this.noAudio ? 22 : Math.max(40, this.canvas.height - 26 * this.tiers.length - 16); }
  xOf(t) { return (t - this.range[0]) / (this.range[1] - this.range[0]) * this.canvas.width; }
  timeAt(x) { return this.range[0] + x / this.canvas.width * (this.range[1] - this.range[0]); }
  resize() {
    const r = this.canvas.getBoundingClientRect();
    this.canvas.width = Math.max(100, Math.round(r.width));
    this.canvas.height = Math.max(60, Math.round(r.height));
    this.peaks = null;
  }
  setAudio(samples, rate) { this.samples = samples; this.sampleRate = rate; this.peaks = null; }
  computePeaks() {
    const w = this.canvas.width;
    this.peaks = new Float32Array(2 * w);
    if (!this.samples) return;
    for (let x = 0; x < w; ++x) {
      const a = Math.max(0, Math.floor(this.timeAt(x) * this.sampleRate));
      const b = Math.min(this.samples.length, Math.floor(this.timeAt(x + 1) * this.sampleRate));
      let lo = 0, hi = 0;
      for (let i = a; i < b; ++i) { const v = this.samples[i]; if (v < lo) lo = v; if (v > hi) hi = v; }
      this.peaks[2 * x] = lo; this.peaks[2 * x + 1] = hi;
    }
  }
  draw() {
    const g = this.canvas.getContext('2d');
    const w = this.canvas.width, h = this.canvas.height;
    g.fillStyle = '#1a1d21';
    g.fillRect(0, 0, w, h);
    const wh = this.waveHeight;
    if (this.noAudio) {
      g.fillStyle = '#9aa0a6';
      g.font = '12px sans-serif';
      g.fillText('no audio in this bundle: labels only', 8, 15);
    } else {
      if (!this.peaks) this.computePeaks();
      g.strokeStyle = '#6fb3d2';
      g.beginPath();
      const mid = wh / 2;
      for (let x = 0; x < w; ++x) {
        g.moveTo(x + 0.5, mid - this.peaks[2 * x + 1] * mid * 0.95);
        g.lineTo(x + 0.5, mid - this.peaks[2 * x] * mid * 0.95 + 1);
      }
      g.stroke();
    }
    this.boxes = [];
    g.font = '12px sans-serif';
    g.textBaseline = 'middle';
    this.tiers.forEach((tier, ti) => {
      const y0 = wh + 4 + 26 * ti, y1 = y0 + 22;
      tier.segments.forEach(([s, e, label], i) => {
        const x0 = this.xOf(s), x1 = Math.max(this.xOf(e), x0 + 1);
        const looped = this.loop && this.loop.tier === ti && this.loop.index === i;
        const current = this.time >= s && this.time < e;
        g.fillStyle = looped ? '#8a5a10' : current ? '#3d4f66' : (i % 2 ? '#2c3138' : '#333941');
        g.fillRect(x0, y0, x1 - x0, y1 - y0);
        g.strokeStyle = '#555';
        g.strokeRect(x0 + 0.5, y0 + 0.5, x1 - x0 - 1, y1 - y0 - 1);
        g.fillStyle = '#e6e6e6';
        if (g.measureText(label).width < x1 - x0 - 2) g.fillText(label, (x0 + x1) / 2 - g.measureText(label).width / 2, (y0 + y1) / 2);
        this.boxes.push({ tier: ti, index: i, x0, x1, y0, y1, segment: { tier: ti, index: i, start: s, end: e, label } });
      });
      g.fillStyle = '#9aa0a6';
      g.fillText(tier.name, 4, y0 - 0 + 11);
    });
    const x = this.xOf(this.time);
    g.strokeStyle = '#f0a030';
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(x, 0); g.lineTo(x, h); g.stroke();
    g.lineWidth = 1;
    g.textBaseline = 'alphabetic';
  }
  // CSS-pixel rectangle of segment `index` of tier `tier` (tests click it).
  segmentRect(tier, index) {
    const b = this.boxes.find((q) => q.tier === tier && q.index === index);
    if (!b) return null;
    const r = this.canvas.getBoundingClientRect();
    const sx = r.width / this.canvas.width, sy = r.height / this.canvas.height;
    return { x: r.left + b.x0 * sx, y: r.top + b.y0 * sy, width: (b.x1 - b.x0) * sx, height: (b.y1 - b.y0) * sy };
  }
}
