// Playback of a time series: which time is shown, when the next one is due, and whether it may be
// shown yet. A step is due every 1/speed seconds; it is taken only once the next time has every
// tile the view draws (the session fetches it ahead while playing), otherwise the player waits and
// counts a stall (once per step it waited for). It loops from the last time to the first. Pure:
// the app calls tick() every frame with the clock and the session's answer.

export const DEFAULT_SPEED = 5;  // time steps per second
export const MAX_SPEED = 60;

export class Playback {
  /** count: number of times; at: the time index shown first. */
  constructor(count, at = 0) {
    this.count = count;
    this.time = at;
    this.playing = false;
    this.speed = DEFAULT_SPEED;
    this.dueAt = 0;
    this.stalls = 0;   // steps that had to wait for tiles
    this.steps = 0;    // steps taken while playing
    this.waiting = false;
  }

  /** The time to fetch ahead: the next one while playing, else -1. */
  get ahead() {
    return this.playing && this.count > 1 ? (this.time + 1) % this.count : -1;
  }

  play(now) {
    if (this.count < 2) return;
    this.playing = true;
    this.dueAt = now + 1000 / this.speed;
    this.waiting = false;
  }

  pause() {
    this.playing = false;
    this.waiting = false;
  }

  /** Steps per second, in (0, MAX_SPEED]; returns null or a message. */
  setSpeed(v) {
    if (!(Number.isFinite(v) && v > 0 && v <= MAX_SPEED)) return `speed: expected steps per second in (0, ${MAX_SPEED}]`;
    this.speed = v;
    return null;
  }

  /** Shows time index t (wrapping); a step taken by hand. */
  seek(t) {
    this.time = ((t % this.count) + this.count) % this.count;
    this.waiting = false;
  }

  /**
   * One frame: returns the time index to show now if a step is taken, else -1.
   * aheadReady: the session has every tile of `ahead` that the view draws.
   */
  tick(now, aheadReady) {
    if (!this.playing || now < this.dueAt) return -1;
    if (!aheadReady) {
      if (!this.waiting) this.stalls += 1;
      this.waiting = true;
      return -1;
    }
    const waited = this.waiting;
    this.waiting = false;
    this.time = (this.time + 1) % this.count;
    this.steps += 1;
    // The next step is due one period after this one was due (a steady cadence), or one period
    // from now when this one had to wait (no burst of steps to catch up after a stall).
    this.dueAt = (waited ? now : this.dueAt) + 1000 / this.speed;
    return this.time;
  }
}
