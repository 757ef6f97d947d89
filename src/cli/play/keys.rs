//! What the technician's keys do (the list itself is [`super::hud::KEYS`]), and the
//! heads-up line they read the state from.

use super::{App, LAYOUT_CYCLE};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};
use winit::window::Fullscreen;

impl App {
    pub(super) fn hud_text(&self) -> String {
        if let Some(feed) = &self.live {
            let (shown, status) = feed.latest();
            return format!(
                "{}  {:5.1} fps  dropped {}  {}{}  eye sep {:.0} mm  ? keys",
                status.line(shown.as_ref(), feed.now_s()),
                self.fps,
                self.dropped,
                self.layout,
                if self.swap { " (swapped)" } else { "" },
                1000.0 * self.rig.eye_separation,
            );
        }
        let m = &self.item().motion;
        format!(
            "{} [{}/{}]  {:6.2}/{:.2} s  frame {}  {:5.1} fps  dropped {}  {}{}  eye sep {:.0} mm  x{:.1}{}{}  ? keys",
            m.name,
            self.current + 1,
            self.items.len(),
            self.time_s,
            self.duration(),
            self.frame_index(self.time_s),
            self.fps,
            self.dropped,
            self.layout,
            if self.swap { " (swapped)" } else { "" },
            1000.0 * self.rig.eye_separation,
            self.speed,
            if self.looping { "  loop" } else { "" },
            if self.playing { "" } else { "  paused" },
        )
    }

    pub(super) fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) {
        let shift = self.mods.shift_key();
        let step = 1.0 / self.item().motion.frame_rate as f64;
        match key {
            Key::Named(NamedKey::Space) => self.playing = !self.playing,
            Key::Named(NamedKey::ArrowRight) => {
                self.time_s =
                    (self.time_s + if shift { 10.0 } else { 1.0 }).min(self.duration() - 1e-9)
            }
            Key::Named(NamedKey::ArrowLeft) => {
                self.time_s = (self.time_s - if shift { 10.0 } else { 1.0 }).max(0.0)
            }
            Key::Named(NamedKey::Home) => self.time_s = 0.0,
            Key::Named(NamedKey::Tab) => {
                let i = LAYOUT_CYCLE
                    .iter()
                    .position(|l| *l == self.layout)
                    .unwrap_or(0);
                let n = LAYOUT_CYCLE.len();
                self.layout = LAYOUT_CYCLE[if shift { (i + n - 1) % n } else { (i + 1) % n }];
            }
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Character(c) => match c.as_str() {
                "q" | "Q" => event_loop.exit(),
                "," => {
                    self.playing = false;
                    self.time_s = (self.time_s - step).max(0.0);
                }
                "." => {
                    self.playing = false;
                    self.time_s = (self.time_s + step).min(self.duration() - 1e-9);
                }
                // In tenths, so the speed reads 1.1 and not 1.1000000000000001.
                "[" => self.speed = ((self.speed * 10.0).round() - 1.0).max(1.0) / 10.0,
                "]" => self.speed = ((self.speed * 10.0).round() + 1.0).min(40.0) / 10.0,
                "l" | "L" => self.looping = !self.looping,
                "s" | "S" => self.swap = !self.swap,
                "-" => self.rig.eye_separation = (self.rig.eye_separation - 0.005).max(0.0),
                "=" | "+" => self.rig.eye_separation = (self.rig.eye_separation + 0.005).min(0.2),
                "0" => {
                    self.speed = 1.0;
                    self.rig.eye_separation = self.base_eye_sep;
                }
                "n" | "N" => {
                    let i = self.current + 1;
                    self.go_to(i);
                }
                "p" | "P" => {
                    let i = self.current + self.items.len() - 1;
                    self.go_to(i);
                }
                "h" | "H" => self.hud = !self.hud,
                "m" | "M" => self.sync_mark = !self.sync_mark,
                "f" | "F" => {
                    self.fullscreen = !self.fullscreen;
                    if let Some(g) = &self.gpu {
                        g.window.set_fullscreen(
                            self.fullscreen
                                .then(|| Fullscreen::Borderless(g.window.current_monitor())),
                        );
                    }
                }
                "?" => self.help = !self.help,
                _ => {}
            },
            _ => {}
        }
    }
}
