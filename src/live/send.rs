//! The sending end, for rehearsal without a suit: any capture (or humanoid motion) as a
//! live stream. The landmarks sent are the capture's own, mapped by the same presets as
//! offline; a humanoid motion sends its joints' landmark points.

use super::{encode, Landmarks, LiveError, Protocol};
use crate::humanoid::retarget::landmark_point;
use crate::humanoid::Model;
use crate::mocap::mapping::{self, ALL_LANDMARKS};
use crate::mocap::Capture;
use crate::pipeline::Loaded;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The landmark frames of a loaded motion, and their rate.
pub fn landmark_frames(model: &Model, loaded: &Loaded) -> Result<(Vec<Landmarks>, f64), LiveError> {
    match &loaded.capture {
        Some(Capture::Skeleton(c)) => {
            let t = mapping::skeleton_landmarks(c, None)?;
            Ok((t.frames, t.frame_rate))
        }
        Some(Capture::Markers(m)) => {
            let t = mapping::marker_landmarks(m, None)?;
            Ok((t.frames, t.frame_rate))
        }
        None => {
            let points: Vec<_> = ALL_LANDMARKS
                .iter()
                .map(|&l| Ok((l, landmark_point(model, l)?)))
                .collect::<Result<_, LiveError>>()?;
            let mut out = Vec::with_capacity(loaded.motion.len());
            for pose in &loaded.motion.frames {
                let links = model.fk(pose)?;
                let lm: Landmarks = points
                    .iter()
                    .map(|&(l, (i, p))| (l, links.point(i, p)))
                    .collect();
                out.push(lm);
            }
            Ok((out, loaded.motion.frame_rate as f64))
        }
    }
}

/// Which source frame the sender's `k`-th frame is: the one showing at `k / rate` seconds,
/// the source looped.
pub fn schedule(frames: usize, source_rate: f64, rate: f64, k: u64) -> usize {
    let duration = frames as f64 / source_rate;
    let t = k as f64 / rate;
    (((t % duration) * source_rate).floor() as usize).min(frames.saturating_sub(1))
}

/// What a run of the sender did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct SendReport {
    pub datagrams: u64,
    pub frames: u64,
    pub seconds: f64,
}

/// Sends `frames` (recorded at `source_rate`) to `to` at `rate` frames per second (the
/// nearest source frame at each send time), once or looping, until `stop` is set. Each
/// frame carries its sequence number and the time since the stream began.
pub fn send(
    protocol: Protocol,
    to: SocketAddr,
    frames: &[Landmarks],
    source_rate: f64,
    rate: f64,
    looping: bool,
    stop: &AtomicBool,
) -> Result<SendReport, LiveError> {
    if frames.is_empty() || !(rate.is_finite() && rate > 0.0) {
        return Err(LiveError::NothingToSend {
            frames: frames.len(),
            rate,
        });
    }
    let bind: SocketAddr = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }
        .parse()
        .expect("literal");
    let socket = UdpSocket::bind(bind).map_err(|source| LiveError::Net {
        what: "cannot open a UDP socket".into(),
        source,
    })?;
    let duration = frames.len() as f64 / source_rate;
    let start = Instant::now();
    let mut report = SendReport::default();
    let mut k: u64 = 0;
    while !stop.load(Ordering::Relaxed) {
        let t = k as f64 / rate;
        if !looping && t >= duration {
            break;
        }
        let due = start + Duration::from_secs_f64(t);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        let frame = &frames[schedule(frames.len(), source_rate, rate, k)];
        for d in encode(protocol, k, t, frame)? {
            socket.send_to(&d, to).map_err(|source| LiveError::Net {
                what: format!("cannot send to {to}"),
                source,
            })?;
            report.datagrams += 1;
        }
        report.frames += 1;
        k += 1;
    }
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}
