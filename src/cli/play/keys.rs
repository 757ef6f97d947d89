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
                self.presenter.fps,
                self.presenter.dropped,
                self.layout,
                if self.swap { " (swapped)" } else { "" },
                1000.0 * self.rig.eye_separation,
            );
        }
        let m = &self.item().motion;
        let p = &self.playback;
        format!(
            "{} [{}/{}]  {:6.2}/{:.2} s  frame {}  {:5.1} fps  dropped {}  {}{}  eye sep {:.0} mm  x{:.1}{}{}  ? keys",
            m.name,
            p.current() + 1,
            p.len(),
            p.time_s,
            p.duration(),
            p.frame(),
            self.presenter.fps,
            self.presenter.dropped,
            self.layout,
            if self.swap { " (swapped)" } else { "" },
            1000.0 * self.rig.eye_separation,
            p.speed,
            if p.looping { "  loop" } else { "" },
            if p.playing { "" } else { "  paused" },
        )
    }

    pub(super) fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) {
        let shift = self.mods.shift_key();
        let jump = if shift { 10.0 } else { 1.0 };
        let p = &mut self.playback;
        match key {
            Key::Named(NamedKey::Space) => p.playing = !p.playing,
            Key::Named(NamedKey::ArrowRight) => p.seek_by(jump),
            Key::Named(NamedKey::ArrowLeft) => p.seek_by(-jump),
            Key::Named(NamedKey::Home) => p.time_s = 0.0,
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
                "," => p.step(-1),
                "." => p.step(1),
                "[" => p.slower(),
                "]" => p.faster(),
                "l" | "L" => p.looping = !p.looping,
                "s" | "S" => self.swap = !self.swap,
                "-" => self.rig.eye_separation = (self.rig.eye_separation - 0.005).max(0.0),
                "=" | "+" => self.rig.eye_separation = (self.rig.eye_separation + 0.005).min(0.2),
                "0" => {
                    p.speed = 1.0;
                    self.rig.eye_separation = self.base_eye_sep;
                }
                "n" | "N" => p.next(),
                "p" | "P" => p.previous(),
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
