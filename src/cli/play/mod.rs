//! `odori play`: the theatre. A window (or a fullscreen monitor) presenting with vsync in
//! any stereo layout; in frame-sequential mode one eye per display refresh for shutter
//! glasses, with the eye chosen by the refresh count measured from presentation times, so a
//! dropped refresh costs one wrong frame and never swaps the eyes for the rest of the show.

mod hud;
mod keys;
mod start;

pub use start::run;

use anyhow::{bail, Context};
use odori::humanoid::{Model, Motion};
use odori::output::Size;
use odori::playback::{Playback, Presenter};
use odori::render::scene::{humanoid_scene, MeshLibrary};
use odori::render::surface::{FrameGrab, Overlay, SurfaceTarget};
use odori::render::{GpuContext, Renderer};
use odori::stereo::{Eye, Layout, StagePlacement, StereoRig};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::ModifiersState;
use winit::window::{Fullscreen, Window, WindowId};

use hud::KEYS;

#[derive(clap::Args, Debug)]
pub struct PlayArgs {
    /// Motions to play in order (any file odori reads); without any, the built-in dance.
    pub motions: Vec<PathBuf>,
    /// The theatre; the session file also holds the display, the playlist and [live].
    #[command(flatten)]
    pub stereo: super::args::StereoArgs,
    /// Window size (ignored fullscreen).
    #[arg(long)]
    pub size: Option<Size>,
    #[arg(long)]
    pub fullscreen: bool,
    /// With --fullscreen: take the monitor exclusively in its fastest video mode at its
    /// size (e.g. 120 Hz for shutter glasses) instead of a borderless window.
    #[arg(long, requires = "fullscreen")]
    pub exclusive: bool,
    /// Monitor for fullscreen: its index in the system's list or part of its name.
    #[arg(long)]
    pub monitor: Option<String>,
    /// A corner square, white on left-eye frames, black on right-eye ones.
    #[arg(long)]
    pub sync_mark: bool,
    /// Start with the heads-up line hidden.
    #[arg(long)]
    pub no_hud: bool,
    /// Start paused at this frame of the first motion.
    #[arg(long)]
    pub start_frame: Option<usize>,
    #[arg(long)]
    pub paused: bool,
    /// Quit after presenting this many frames (for tests and timing).
    #[arg(long)]
    pub quit_after: Option<u64>,
    /// Write one JSON line per presented frame (index, refresh, eye, time, interval).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Save what the window shows at presented frame K to FILE (`K:FILE.png`).
    #[arg(long)]
    pub screenshot: Option<String>,
    /// Drive the humanoid from a live stream: mvn://HOST:PORT (Xsens MVN), vmc://HOST:PORT
    /// (VMC over OSC), HOST where to listen (0.0.0.0: every interface); natnet://SERVER
    /// (OptiTrack Motive).
    #[arg(long, conflicts_with = "motions")]
    pub live: Option<String>,
    /// With --live: take datagrams from this host only; others are ignored and logged.
    #[arg(long)]
    pub from: Option<String>,
    /// With --live: write the performance to this .bvh as it arrives (whole frames).
    #[arg(long)]
    pub record: Option<PathBuf>,
}

struct Item {
    motion: Motion,
    placement: StagePlacement,
    repeat: u32,
}

struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    hud_overlay: Option<(Overlay, String)>,
    help_overlay: Option<Overlay>,
    marks: Option<(Overlay, Overlay)>,
}

struct App {
    ctx: GpuContext,
    model: Model,
    library: MeshLibrary,
    items: Vec<Item>,
    rig: StereoRig,
    base_eye_sep: f32,
    layout: Layout,
    swap: bool,
    sync_mark: bool,
    hud: bool,
    help: bool,
    fullscreen: bool,
    exclusive: bool,
    monitor: Option<String>,
    size: Size,
    playback: Playback,
    presenter: Presenter,
    /// The clock presents are timed on.
    started: Instant,
    mods: ModifiersState,
    quit_after: Option<u64>,
    log: Option<std::io::BufWriter<std::fs::File>>,
    screenshot: Option<(u64, PathBuf)>,
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    live: Option<odori::live::LiveFeed>,
}

const LAYOUT_CYCLE: [Layout; 8] = [
    Layout::FrameSeq,
    Layout::Sbs,
    Layout::SbsHalf,
    Layout::Tb,
    Layout::TbHalf,
    Layout::FramePacking,
    Layout::Anaglyph,
    Layout::Mono,
];

impl App {
    fn item(&self) -> &Item {
        &self.items[self.playback.current()]
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let monitor = match &self.monitor {
            None => None,
            Some(m) => {
                let all: Vec<_> = event_loop.available_monitors().collect();
                let found = match m.parse::<usize>() {
                    Ok(i) => all.get(i).cloned(),
                    Err(_) => all
                        .iter()
                        .find(|h| h.name().is_some_and(|n| n.contains(m.as_str())))
                        .cloned(),
                };
                let names: Vec<String> = all
                    .iter()
                    .enumerate()
                    .map(|(i, h)| format!("{i}: {}", h.name().unwrap_or_default()))
                    .collect();
                Some(found.with_context(|| {
                    format!(
                        "--monitor {m}: no such monitor (there are: {})",
                        names.join(", ")
                    )
                })?)
            }
        };
        let mut attrs = Window::default_attributes()
            .with_title("odori")
            .with_inner_size(winit::dpi::PhysicalSize::new(self.size.0, self.size.1));
        if self.fullscreen {
            let chosen = monitor.clone().or_else(|| event_loop.primary_monitor());
            let mode = self
                .exclusive
                .then_some(chosen.as_ref())
                .flatten()
                .and_then(|m| {
                    let size = m.size();
                    m.video_modes()
                        .filter(|v| v.size() == size)
                        .max_by_key(|v| v.refresh_rate_millihertz())
                });
            match mode {
                Some(v) => {
                    eprintln!(
                        "odori: exclusive fullscreen {}x{} at {:.2} Hz",
                        v.size().width,
                        v.size().height,
                        v.refresh_rate_millihertz() as f64 / 1000.0
                    );
                    attrs = attrs.with_fullscreen(Some(Fullscreen::Exclusive(v)));
                }
                None => {
                    if self.exclusive {
                        eprintln!("odori: warning: no exclusive video mode found; borderless fullscreen instead");
                    }
                    attrs = attrs.with_fullscreen(Some(Fullscreen::Borderless(monitor.clone())));
                }
            }
        }
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .context("cannot open a window")?,
        );
        if let Some(hz) = window
            .current_monitor()
            .and_then(|m| m.refresh_rate_millihertz())
        {
            self.presenter.set_refresh_hz(hz as f64 / 1000.0);
        }
        let surface = self
            .ctx
            .instance
            .create_surface(window.clone())
            .context("cannot make a drawing surface for the window")?;
        if !self.ctx.adapter.is_surface_supported(&surface) {
            bail!(
                "the GPU adapter {} cannot present to this window",
                self.ctx.adapter_name()
            );
        }
        let caps = surface.get_capabilities(&self.ctx.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or(caps.formats.first().copied())
            .context("the surface offers no formats")?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&self.ctx.adapter, size.width.max(1), size.height.max(1))
            .context("the surface cannot be configured")?;
        config.format = format;
        config.present_mode = wgpu::PresentMode::Fifo;
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | (caps.usages & (wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC));
        config.desired_maximum_frame_latency = 2;
        surface.configure(&self.ctx.device, &config);
        let renderer = Renderer::new(&self.ctx, &self.library.meshes, format);
        let marks = config
            .usage
            .contains(wgpu::TextureUsages::COPY_DST)
            .then(|| {
                (
                    Overlay::new(&self.ctx, &hud::square(48, true), format),
                    Overlay::new(&self.ctx, &hud::square(48, false), format),
                )
            });
        if marks.is_none() {
            eprintln!(
                "odori: warning: this surface cannot take copies: no heads-up line or sync mark"
            );
        }
        let help: Vec<String> = std::iter::once("keys:".to_string())
            .chain(KEYS.iter().map(|(k, v)| format!("  {k:<14} {v}")))
            .collect();
        let help_overlay = marks
            .is_some()
            .then(|| Overlay::new(&self.ctx, &hud::text_image(&help, size.width, 2), format));
        eprintln!(
            "odori: playing on {} in a {}x{} {format:?} surface, {} layout; press ? for the keys",
            self.ctx.adapter_name(),
            size.width,
            size.height,
            self.layout
        );
        self.gpu = Some(Gpu {
            window,
            surface,
            config,
            renderer,
            hud_overlay: None,
            help_overlay,
            marks,
        });
        Ok(())
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let interval = self.presenter.begin(self.started.elapsed().as_secs_f64());
        self.playback.advance(interval.unwrap_or(0.0));
        let frame_seq = self.layout == Layout::FrameSeq;
        let parity = self.presenter.parity();
        let pair_time = self.presenter.pair_time(frame_seq, self.playback.time_s);
        let hud_text = self.hud.then(|| self.hud_text());
        let gpu = self.gpu.as_mut().expect("window open");
        let (w, h) = (gpu.config.width, gpu.config.height);
        let plans = self.layout.plan_surface(w, h, self.swap)?;
        let plan = if frame_seq { &plans[parity] } else { &plans[0] };
        let eye = if frame_seq {
            plan.views[0].eye
        } else {
            Eye::Centre
        };
        let item = &self.items[self.playback.current()];
        let f = self.playback.frame_at(pair_time);
        // Live: the newest pose the receiver solved, whatever arrived since the last present.
        let live = self.live.as_ref().map(|feed| {
            let (shown, status) = feed.latest();
            (shown, status, feed.now_s())
        });
        let links = match &live {
            Some((Some(shown), _, _)) => self.model.fk(&shown.pose)?,
            Some((None, _, _)) => self.model.fk(&odori::humanoid::Pose::rest())?,
            None => self.model.fk(&item.motion.frames[f])?,
        };
        let scene = humanoid_scene(&self.model, &links, &item.placement);
        let surface_texture = match gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gpu.surface.configure(&self.ctx.device, &gpu.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let target = SurfaceTarget::new(surface_texture);
        // The heads-up line goes into each eye's image at the same place (zero parallax):
        // in packed layouts once per eye, wrapped to the eye's width.
        let eye_views: Vec<(u32, u32, u32)> = if frame_seq || plan.anaglyph {
            vec![(0, 0, w)]
        } else {
            plan.views
                .iter()
                .map(|v| (v.viewport.x, v.viewport.y, v.viewport.width))
                .collect()
        };
        let eye_w = eye_views.iter().map(|v| v.2).min().unwrap_or(w);
        if let Some(text) = &hud_text {
            let key = format!("{eye_w}|{text}");
            let stale = gpu.hud_overlay.as_ref().is_none_or(|(_, t)| *t != key);
            if stale && gpu.marks.is_some() && self.presenter.presents.is_multiple_of(15) {
                let lines = hud::wrap(text, (eye_w.saturating_sub(12) / 8).max(8) as usize);
                let img = hud::text_image(&lines, eye_w, 1);
                gpu.hud_overlay = Some((Overlay::new(&self.ctx, &img, gpu.config.format), key));
            }
        }
        let shoot = self
            .screenshot
            .as_ref()
            .is_some_and(|(k, _)| *k == self.presenter.presents);
        let mut grab = None;
        let ctx = &self.ctx;
        let (hud_on, help_on, mark_on) = (self.hud, self.help, self.sync_mark);
        let texture = &target.texture.texture;
        gpu.renderer
            .render(ctx, &target, plan, &scene, &self.rig, |enc| {
                if mark_on {
                    if let Some((white, black)) = &gpu.marks {
                        // Left-eye frames white; in packed layouts the left eye's own corner.
                        let left = if frame_seq { eye == Eye::Left } else { true };
                        let m = if left { white } else { black };
                        let y = h.saturating_sub(48);
                        m.copy_into(enc, texture, 0, y);
                    }
                }
                if hud_on {
                    if let Some((o, _)) = &gpu.hud_overlay {
                        for (x, y, _) in &eye_views {
                            o.copy_into(enc, texture, *x, *y);
                        }
                    }
                }
                if help_on {
                    if let Some(o) = &gpu.help_overlay {
                        o.copy_into(enc, texture, 20, 30);
                    }
                }
                if shoot && gpu.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
                    grab = Some(FrameGrab::record(ctx, enc, texture));
                }
            })?;
        if let Some(g) = grab {
            let img = g.read(&self.ctx)?;
            let path = &self.screenshot.as_ref().expect("asked").1;
            odori::output::write_png(path, &img)?;
        } else if shoot {
            eprintln!("odori: warning: this surface cannot be read back: no screenshot");
        }
        gpu.window.pre_present_notify();
        self.ctx.queue.present(target.texture);
        let present_s = self.live.as_ref().map(|f| f.now_s());
        if let Some(log) = &mut self.log {
            let line = serde_json::json!({
                "present": self.presenter.presents, "refresh": self.presenter.refresh, "eye": format!("{eye:?}"),
                "layout": self.layout.to_string(), "item": self.playback.current(), "motion_frame": f,
                "time_s": self.playback.time_s, "playing": self.playback.playing,
                "speed": self.playback.speed, "looping": self.playback.looping, "swap": self.swap,
                "eye_sep_mm": (self.rig.eye_separation * 1000.0).round(),
                "hud": self.hud, "help": self.help, "sync_mark": self.sync_mark,
                "fullscreen": self.fullscreen,
                "interval_s": interval.unwrap_or(0.0), "dropped": self.presenter.dropped,
            });
            let mut line = line;
            if let Some((shown, status, now)) = &live {
                line["live"] = serde_json::json!({
                    "status": status,
                    "index": shown.as_ref().map(|s| s.index),
                    "seq": shown.as_ref().and_then(|s| s.seq),
                    "stream_time_s": shown.as_ref().and_then(|s| s.stream_time_s),
                    // Motion to photon: the stream's timestamp to this present, just made.
                    "latency_s": shown.as_ref().and_then(|s| status.latency_s(s, present_s.unwrap_or(*now))),
                    "stopped": status.stopped(),
                    "angles": shown.as_ref().map(|s| s.pose.angles.clone()),
                    "root": shown.as_ref().map(|s| s.pose.root_position.to_array()),
                });
            }
            writeln!(log, "{line}")?;
            // Whole lines as they happen, for a tool (or a test) following the log.
            log.flush()?;
        }
        self.presenter.end();
        if self
            .quit_after
            .is_some_and(|n| self.presenter.presents >= n)
        {
            event_loop.exit();
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(g) = &mut self.gpu {
                    g.config.width = size.width.max(1);
                    g.config.height = size.height.max(1);
                    g.surface.configure(&self.ctx.device, &g.config);
                }
            }
            WindowEvent::ModifiersChanged(m) => self.mods = m.state(),
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, &event.logical_key);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame(event_loop) {
                    self.error = Some(e);
                    event_loop.exit();
                }
                if let Some(g) = &self.gpu {
                    g.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}
