//! Starting a show: the session and the command line merged into the player's state, the
//! playlist loaded, the event loop run, and the frame-time summary printed at the end.

use super::{App, Item, PlayArgs};
use anyhow::{bail, Context};
use odori::humanoid::Model;
use odori::output::Size;
use odori::playback::{Entry, Playback, Presenter};
use odori::render::scene::MeshLibrary;
use odori::render::stage_for;
use odori::render::GpuContext;
use odori::stereo::Layout;
use std::io::Write;
use std::path::PathBuf;
use winit::event_loop::EventLoop;
use winit::keyboard::ModifiersState;

pub fn run(a: PlayArgs) -> anyhow::Result<()> {
    let session = a.stereo.session()?;
    let model = Model::builtin()?;
    let rig = a.stereo.rig(session.as_ref())?;
    let eye_sep = rig.eye_separation;
    let mut files: Vec<(PathBuf, u32)> = a.motions.iter().map(|p| (p.clone(), 1)).collect();
    if files.is_empty() {
        if let Some(s) = &session {
            files = s.items.clone();
        }
    }
    let mut items = Vec::new();
    for (path, repeat) in &files {
        let motion = crate::cli::load(&model, path, None)?.motion;
        if motion.is_empty() {
            bail!("{}: no frames to play", path.display());
        }
        items.push(Item {
            placement: stage_for(&motion, &rig),
            motion,
            repeat: *repeat,
        });
    }
    let live_url = a
        .live
        .clone()
        .or(session.as_ref().and_then(|s| s.live_url.clone()));
    let from = a
        .from
        .clone()
        .or(session.as_ref().and_then(|s| s.live_from.clone()));
    let record = a
        .record
        .clone()
        .or(session.as_ref().and_then(|s| s.live_record.clone()));
    if live_url.is_none() && (from.is_some() || record.is_some()) {
        bail!("--from and --record go with --live URL (or a session's [live] url)");
    }
    let live = match &live_url {
        None => None,
        Some(u) => {
            let url: odori::live::LiveUrl = u.parse()?;
            let from = from
                .as_deref()
                .map(|h| {
                    std::net::ToSocketAddrs::to_socket_addrs(&(h, 0))
                        .ok()
                        .and_then(|mut it| it.next())
                        .map(|sa| sa.ip())
                        .with_context(|| format!("--from {h}: not a host this machine can resolve"))
                })
                .transpose()?;
            if let Some(r) = &record {
                odori::pipeline::check_motion_output(r)?;
                if !r.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")) {
                    bail!("--record {}: the live recording is a .bvh", r.display());
                }
            }
            let feed = odori::live::LiveFeed::start(&url, from, model.clone(), record.clone())?;
            eprintln!(
                "odori: listening for {} on {}{}",
                url.protocol.name(),
                feed.local_addr,
                from.map_or(String::new(), |f| format!(", from {f} only"))
            );
            items.clear();
            let rest = odori::humanoid::Motion {
                name: format!("live {u}"),
                frame_rate: 60.0,
                frames: vec![odori::humanoid::Pose::rest()],
            };
            items.push(Item {
                placement: stage_for(&rest, &rig),
                motion: rest,
                repeat: 1,
            });
            Some(feed)
        }
    };
    if items.is_empty() {
        let motion = odori::pipeline::default_dance(&model)?;
        items.push(Item {
            placement: stage_for(&motion, &rig),
            motion,
            repeat: 1,
        });
    }
    let size = a
        .size
        .or(session.as_ref().and_then(|s| s.size))
        .unwrap_or(Size(1280, 720));
    let screenshot = match &a.screenshot {
        None => None,
        Some(s) => {
            let (k, f) = s
                .split_once(':')
                .with_context(|| format!("--screenshot {s}: expected K:FILE.png"))?;
            Some((
                k.parse::<u64>()
                    .with_context(|| format!("--screenshot {s}: K must be a frame count"))?,
                PathBuf::from(f),
            ))
        }
    };
    let log = a
        .log
        .as_ref()
        .map(|p| {
            std::fs::File::create(p)
                .map(std::io::BufWriter::new)
                .with_context(|| format!("{}: cannot write", p.display()))
        })
        .transpose()?;
    let start = a.start_frame.unwrap_or(0);
    let first_rate = items[0].motion.frame_rate as f64;
    let entries = items
        .iter()
        .map(|i| Entry {
            duration_s: i.motion.duration() as f64,
            frame_rate: i.motion.frame_rate as f64,
            frames: i.motion.len(),
            repeat: i.repeat,
        })
        .collect();
    let mut playback = Playback::new(entries, start as f64 / first_rate, !a.paused);
    playback.playlist_loop = session.as_ref().is_some_and(|s| s.looping);
    playback.pause_s = session.as_ref().map_or(0.0, |s| s.pause_s);
    let mut app = App {
        ctx: GpuContext::headless()?,
        library: MeshLibrary::for_model(&model),
        model,
        items,
        rig,
        base_eye_sep: eye_sep,
        layout: a.stereo.layout(session.as_ref(), Layout::FrameSeq),
        swap: a.stereo.swap(session.as_ref()),
        sync_mark: a.sync_mark || session.as_ref().is_some_and(|s| s.sync_mark),
        hud: !a.no_hud,
        help: false,
        fullscreen: a.fullscreen || session.as_ref().is_some_and(|s| s.fullscreen),
        exclusive: a.exclusive || session.as_ref().is_some_and(|s| s.exclusive),
        monitor: a.monitor.clone().or(session
            .as_ref()
            .and_then(|s| s.monitor.as_ref().map(|m| m.to_string()))),
        size,
        playback,
        presenter: Presenter::new(60.0),
        started: std::time::Instant::now(),
        mods: ModifiersState::empty(),
        quit_after: a.quit_after,
        log,
        screenshot,
        gpu: None,
        error: None,
        live,
    };
    let event_loop = EventLoop::new().context(
        "cannot reach the display (is DISPLAY set? under no desktop, run inside xvfb-run)",
    )?;
    event_loop
        .run_app(&mut app)
        .context("the window's event loop failed")?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if let Some(l) = &mut app.log {
        l.flush()?;
    }
    let mut iv = app.presenter.intervals.clone();
    if !iv.is_empty() {
        iv.sort_by(f64::total_cmp);
        let q = |p: f64| iv[((iv.len() - 1) as f64 * p).round() as usize] * 1000.0;
        eprintln!(
            "odori: {} frames presented, {} dropped; frame time median {:.2} ms, 99th percentile {:.2} ms",
            app.presenter.presents,
            app.presenter.dropped,
            q(0.5),
            q(0.99)
        );
    }
    Ok(())
}
