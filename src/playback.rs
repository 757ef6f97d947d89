//! The player's clock without the window: where in which motion of the playlist a show is
//! (advance, seek, loop, repeat, the pause between items), and which refresh a present
//! lands on (dropped frames, the eye of a frame-sequential pair). Both are plain state
//! driven by seconds, so they are tested without a display and the window code only
//! reads them.

/// What the clock needs to know of one playlist item.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub duration_s: f64,
    pub frame_rate: f64,
    pub frames: usize,
    /// Times it plays before the next item.
    pub repeat: u32,
}

/// Where a show is in its playlist.
///
/// ```
/// use odori::playback::{Entry, Playback};
/// let item = Entry { duration_s: 2.0, frame_rate: 30.0, frames: 60, repeat: 2 };
/// let mut show = Playback::new(vec![item], 0.0, true);
/// show.advance(3.0); // into the second play of the item
/// assert_eq!(show.frame(), 30);
/// show.advance(5.0); // past its end: one item, no loop, so the show stops on its last frame
/// assert_eq!((show.playing, show.frame()), (false, 59));
/// ```
#[derive(Debug, Clone)]
pub struct Playback {
    entries: Vec<Entry>,
    /// After the last item, start again.
    pub playlist_loop: bool,
    /// Seconds of stillness between items.
    pub pause_s: f64,
    current: usize,
    played: u32,
    /// Seconds into the current item.
    pub time_s: f64,
    pub playing: bool,
    /// 0.1 to 4.0, in tenths.
    pub speed: f64,
    /// Loop the current item (the technician's L), whatever its repeat count.
    pub looping: bool,
    /// Seconds of the pause between items still to wait.
    hold_s: Option<f64>,
}

impl Playback {
    /// A playlist of at least one item, starting at `start_s` into the first.
    pub fn new(entries: Vec<Entry>, start_s: f64, playing: bool) -> Playback {
        assert!(!entries.is_empty(), "a playlist has at least one item");
        Playback {
            entries,
            playlist_loop: false,
            pause_s: 0.0,
            current: 0,
            played: 0,
            time_s: start_s.max(0.0),
            playing,
            speed: 1.0,
            looping: false,
            hold_s: None,
        }
    }

    /// The index of the item playing.
    pub fn current(&self) -> usize {
        self.current
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn entry(&self) -> &Entry {
        &self.entries[self.current]
    }

    /// The current item's duration, seconds.
    pub fn duration(&self) -> f64 {
        self.entry().duration_s
    }

    /// The current item's frame shown at `t` seconds into it.
    pub fn frame_at(&self, t: f64) -> usize {
        let e = self.entry();
        ((t * e.frame_rate).floor().max(0.0) as usize).min(e.frames.saturating_sub(1))
    }

    /// The frame shown now.
    pub fn frame(&self) -> usize {
        self.frame_at(self.time_s)
    }

    /// The start of item `index` (wrapping around the playlist).
    pub fn go_to(&mut self, index: usize) {
        self.current = index % self.entries.len();
        self.time_s = 0.0;
        self.played = 0;
        self.hold_s = None;
    }

    pub fn next(&mut self) {
        self.go_to(self.current + 1);
    }

    pub fn previous(&mut self) {
        self.go_to(self.current + self.entries.len() - 1);
    }

    /// `dt` seconds of wall time pass: loops, repeats, the pause between items, the next
    /// item, or the end of the show.
    pub fn advance(&mut self, dt: f64) {
        if let Some(left) = self.hold_s {
            let left = left - dt;
            if left > 0.0 {
                self.hold_s = Some(left);
                return;
            }
            self.hold_s = None;
            if self.current + 1 >= self.entries.len() && !self.playlist_loop {
                self.playing = false;
                return;
            }
            self.next();
            return;
        }
        if !self.playing {
            return;
        }
        self.time_s += dt * self.speed;
        let d = self.duration();
        if self.time_s >= d {
            if self.looping {
                self.time_s %= d.max(1e-6);
                return;
            }
            self.played += 1;
            if self.played < self.entry().repeat {
                self.time_s %= d.max(1e-6);
                return;
            }
            self.time_s = d - 1e-9;
            if self.entries.len() > 1 || self.playlist_loop {
                self.hold_s = Some(self.pause_s);
            } else {
                self.playing = false;
            }
        }
    }

    /// Seconds forward (or back), kept inside the item.
    pub fn seek_by(&mut self, s: f64) {
        self.time_s = (self.time_s + s).clamp(0.0, (self.duration() - 1e-9).max(0.0));
    }

    /// Frames forward (or back), pausing: the technician looks at one frame.
    pub fn step(&mut self, frames: i32) {
        self.playing = false;
        self.seek_by(frames as f64 / self.entry().frame_rate);
    }

    /// A tenth faster (at most 4×).
    pub fn faster(&mut self) {
        // In tenths, so the speed reads 1.1 and not 1.1000000000000001.
        self.speed = ((self.speed * 10.0).round() + 1.0).min(40.0) / 10.0;
    }

    /// A tenth slower (at least 0.1×).
    pub fn slower(&mut self) {
        self.speed = ((self.speed * 10.0).round() - 1.0).max(1.0) / 10.0;
    }
}

/// Which refresh each present lands on.
#[derive(Debug, Clone)]
pub struct Presenter {
    refresh_period: f64,
    last_present_s: Option<f64>,
    /// Refreshes since the start (a present after a drop skips some).
    pub refresh: u64,
    pub presents: u64,
    pub dropped: u64,
    /// Presents per second, smoothed.
    pub fps: f64,
    /// Every interval between presents, seconds.
    pub intervals: Vec<f64>,
    pair_time_s: f64,
}

impl Presenter {
    pub fn new(refresh_hz: f64) -> Presenter {
        Presenter {
            refresh_period: 1.0 / refresh_hz.max(1.0),
            last_present_s: None,
            refresh: 0,
            presents: 0,
            dropped: 0,
            fps: 0.0,
            intervals: Vec::new(),
            pair_time_s: 0.0,
        }
    }

    /// The display's refresh rate, once the window knows it.
    pub fn set_refresh_hz(&mut self, hz: f64) {
        self.refresh_period = 1.0 / hz.max(1.0);
    }

    /// A present begins at `now_s` (any monotonic clock): counts the refreshes since the
    /// last one and the frames dropped, and returns the interval.
    pub fn begin(&mut self, now_s: f64) -> Option<f64> {
        let interval = self.last_present_s.map(|t| now_s - t);
        if let Some(dt) = interval {
            // The first interval includes mapping the window: not a drop.
            let k = if self.presents <= 1 {
                1
            } else {
                ((dt / self.refresh_period).round() as u64).max(1)
            };
            self.dropped += k - 1;
            self.refresh += k;
            self.fps = if self.fps == 0.0 {
                1.0 / dt
            } else {
                0.9 * self.fps + 0.1 / dt.max(1e-6)
            };
            self.intervals.push(dt);
        }
        self.last_present_s = Some(now_s);
        interval
    }

    /// Which eye a frame-sequential present shows: 0 (first) on even refreshes.
    pub fn parity(&self) -> usize {
        (self.refresh % 2) as usize
    }

    /// The instant this present shows: in frame-sequential stereo both eyes of a pair
    /// show the instant of the pair's first eye.
    pub fn pair_time(&mut self, frame_sequential: bool, time_s: f64) -> f64 {
        if !frame_sequential || self.parity() == 0 {
            self.pair_time_s = time_s;
        }
        self.pair_time_s
    }

    /// The present is done.
    pub fn end(&mut self) {
        self.presents += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(duration_s: f64, repeat: u32) -> Entry {
        Entry {
            duration_s,
            frame_rate: 10.0,
            frames: (duration_s * 10.0) as usize,
            repeat,
        }
    }

    #[test]
    fn an_item_repeats_then_the_show_pauses_and_moves_on() {
        let mut p = Playback::new(vec![entry(1.0, 2), entry(2.0, 1)], 0.0, true);
        p.pause_s = 0.5;
        p.advance(0.6);
        p.advance(0.6); // the first play ends: the repeat starts again
        assert_eq!(p.current(), 0);
        assert!((p.time_s - 0.2).abs() < 1e-9, "{}", p.time_s);
        p.advance(0.9); // the repeat ends: held on the last frame
        assert_eq!((p.current(), p.frame()), (0, 9));
        p.advance(0.3); // still in the pause
        assert_eq!(p.current(), 0);
        p.advance(0.3); // the pause is over
        assert_eq!((p.current(), p.time_s), (1, 0.0));
        p.advance(2.5); // the last item ends: no playlist loop, so the show stops
        p.advance(1.0);
        assert!(!p.playing);
        assert_eq!(p.current(), 1);
    }

    #[test]
    fn a_looping_playlist_starts_again_and_a_looped_item_never_ends() {
        let mut p = Playback::new(vec![entry(1.0, 1), entry(1.0, 1)], 0.0, true);
        p.playlist_loop = true;
        p.advance(1.5);
        p.advance(0.0);
        p.advance(1.5);
        p.advance(0.0);
        assert_eq!((p.current(), p.playing), (0, true));
        p.looping = true;
        for _ in 0..25 {
            p.advance(0.3);
        }
        assert_eq!(p.current(), 0);
        assert!(p.time_s < 1.0);
    }

    #[test]
    fn seeking_stays_inside_the_item_and_stepping_pauses() {
        let mut p = Playback::new(vec![entry(3.0, 1)], 1.0, true);
        p.seek_by(10.0);
        assert!(p.time_s < 3.0 && p.frame() == 29);
        p.seek_by(-10.0);
        assert_eq!(p.time_s, 0.0);
        p.step(3);
        assert!(!p.playing);
        assert_eq!(p.frame(), 3);
        p.advance(1.0); // paused: time stands still
        assert_eq!(p.frame(), 3);
        for _ in 0..50 {
            p.faster();
        }
        assert_eq!(p.speed, 4.0);
        for _ in 0..50 {
            p.slower();
        }
        assert_eq!(p.speed, 0.1);
    }

    #[test]
    fn a_late_present_counts_the_refreshes_it_missed() {
        let mut r = Presenter::new(60.0);
        for (k, t) in [0.0, 0.050, 0.0667, 0.0833, 0.1333].into_iter().enumerate() {
            r.begin(t);
            if k == 0 {
                assert_eq!(r.pair_time(true, 0.0), 0.0);
            }
            r.end();
        }
        // 50 ms to map the window (not a drop), then one, one, and three refreshes.
        assert_eq!((r.refresh, r.dropped, r.presents), (6, 2, 5));
    }

    #[test]
    fn both_eyes_of_a_frame_sequential_pair_show_one_instant() {
        let mut r = Presenter::new(120.0);
        let mut shown = Vec::new();
        for k in 0..4 {
            r.begin(k as f64 / 120.0);
            shown.push(r.pair_time(true, k as f64));
            r.end();
        }
        assert_eq!(shown, [0.0, 0.0, 2.0, 2.0]);
    }
}
