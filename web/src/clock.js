// The player's clock. With audio, time is the audio element's currentTime (the recording's
// clock: audio.wav starts at t = 0), so the animation follows the audio; without audio, a
// performance.now() clock at the chosen speed stands in.
export class Clock {
  constructor(audio, startS, endS) {
    this.audio = audio; // HTMLAudioElement or null
    this.startS = startS;
    this.endS = endS;
    this.rate = 1;
    this.loop = null; // {start, end}
    this._t = startS;
    this._playing = false;
    this._wall = 0;
    if (audio) {
      audio.addEventListener('ended', () => { this._playing = false; });
      audio.addEventListener('pause', () => { this._playing = false; });
    }
  }
  get playing() { return this._playing; }
  get time() {
    let t;
    if (this.audio) t = this.audio.currentTime;
    else {
      if (this._playing) {
        const now = performance.now();
        this._t += (now - this._wall) / 1000 * this.rate;
        this._wall = now;
      }
      t = this._t;
    }
    // A looped segment wraps whenever the time is read, not only when a frame is drawn.
    if (this.loop && this._playing && t >= this.loop.end) { this.seek(this.loop.start); t = this.loop.start; }
    return t;
  }
  async play() {
    if (this.loop && (this.time < this.loop.start || this.time >= this.loop.end)) this.seek(this.loop.start);
    else if (this.time >= this.endS - 1e-3) this.seek(this.loop ? this.loop.start : Math.max(0, this.startS));
    if (this.audio) {
      this.audio.playbackRate = this.rate;
      await this.audio.play(); // rejects without a user gesture under strict autoplay rules
      this._playing = true;
    } else {
      this._wall = performance.now();
      this._playing = true;
    }
  }
  pause() {
    if (this.audio) this.audio.pause();
    else this.time; // settle the elapsed time
    this._playing = false;
  }
  seek(t) {
    const c = Math.min(Math.max(t, this.audio ? 0 : this.startS), this.endS);
    if (this.audio) this.audio.currentTime = c;
    else { this._t = c; this._wall = performance.now(); }
  }
  setRate(r) {
    this.rate = r;
    if (this.audio) { this.audio.playbackRate = r; }
    else { this.time; }
  }
  // Called every animation frame: wraps a looped segment, stops at the end.
  tick() {
    const t = this.time;
    if (this.loop && this._playing && t >= this.loop.end) this.seek(this.loop.start);
    if (!this.audio && this._playing && t >= this.endS) { this._t = this.endS; this._playing = false; }
    return this.time;
  }
}
