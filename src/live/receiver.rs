//! The receiving end: one thread per stream listens where it is told, decodes, retargets
//! every frame in arrival order (the offline `Retargeter`, calibrated on the stream's first
//! half second) and leaves only the newest pose for the display to take — no queue. It
//! counts what arrives, what is lost (gaps in the sender's counter), what is garbage and
//! which other senders it ignored, and estimates latency from the stream's own timestamps.

use super::record::Recorder;
use super::{Decoder, LiveError, LiveFrame, LiveUrl};
use crate::humanoid::retarget::Retargeter;
use crate::humanoid::{Model, Pose};
use crate::mocap::mapping::LandmarkTrack;
use std::collections::BTreeSet;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Stream time used to measure the performer's proportions before the first pose.
pub const CALIBRATION_S: f64 = 0.5;
/// A stream silent this long is reported stopped (the last pose is held).
pub const STALE_S: f64 = 0.5;

/// The pose to show, with where it came from.
#[derive(Debug, Clone)]
pub struct Shown {
    pub pose: Pose,
    /// Frames solved so far (1 for the first), the index into the stream's frames.
    pub index: u64,
    pub seq: Option<u64>,
    pub stream_time_s: Option<f64>,
    /// Receiver clock (seconds since the feed started) when the frame's datagram arrived.
    pub arrived_s: f64,
}

/// What the heads-up line and the log say about a stream.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct LiveStatus {
    pub url: String,
    pub frames: u64,
    pub lost: u64,
    pub garbage: u64,
    pub ignored: u64,
    pub rate_hz: f64,
    /// Seconds since the last frame arrived.
    pub silent_s: f64,
    pub calibrating: bool,
    /// Receiver clock minus stream clock, the smallest seen: the transit time is taken as
    /// this minimum (zero on one machine).
    pub clock_offset_s: Option<f64>,
    pub error: Option<String>,
}

impl LiveStatus {
    pub fn stopped(&self) -> bool {
        self.frames > 0 && self.silent_s > STALE_S
    }

    /// Motion-to-photon latency of `shown` if it is presented at receiver time `now_s`.
    pub fn latency_s(&self, shown: &Shown, now_s: f64) -> Option<f64> {
        Some(now_s - (shown.stream_time_s? + self.clock_offset_s?))
    }

    /// The heads-up line.
    pub fn line(&self, shown: Option<&Shown>, now_s: f64) -> String {
        let mut s = format!(
            "live {} | {:.1} Hz | lost {} | garbage {} | ignored {}",
            self.url, self.rate_hz, self.lost, self.garbage, self.ignored
        );
        if let Some(l) = shown.and_then(|sh| self.latency_s(sh, now_s)) {
            s += &format!(" | latency {:.1} ms", l * 1e3);
        }
        if self.frames == 0 {
            s += " | waiting for the stream";
        } else if self.stopped() {
            s += &format!(
                " | stream stopped {:.1} s ago, holding the last pose",
                self.silent_s
            );
        } else if self.calibrating {
            s += " | calibrating";
        }
        if let Some(e) = &self.error {
            s += &format!(" | {e}");
        }
        s
    }
}

#[derive(Default)]
struct Shared {
    shown: Option<Shown>,
    status: LiveStatus,
    last_arrival: Option<f64>,
}

/// A running receiver. Dropping it stops the thread.
pub struct LiveFeed {
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    start: Instant,
    thread: Option<std::thread::JoinHandle<()>>,
    pub local_addr: SocketAddr,
}

impl LiveFeed {
    /// Listens on `url`'s address; with `from`, takes datagrams from that host only.
    pub fn start(
        url: &LiveUrl,
        from: Option<IpAddr>,
        model: Model,
        record: Option<std::path::PathBuf>,
    ) -> Result<LiveFeed, LiveError> {
        let mut decoder = Decoder::new(url.protocol)?;
        // NatNet names the server: listen on its data port on every interface, join Motive's
        // multicast group, and ask the server (command port = data port − 1) for the model
        // definitions until they come.
        let natnet = url.protocol == super::Protocol::Natnet;
        let listen = if natnet {
            SocketAddr::from(([0, 0, 0, 0], url.addr.port()))
        } else {
            url.addr
        };
        let socket = UdpSocket::bind(listen).map_err(|source| LiveError::Net {
            what: format!("{url}: cannot listen on {listen}"),
            source,
        })?;
        let command = SocketAddr::new(url.addr.ip(), url.addr.port().saturating_sub(1));
        if natnet {
            let _ = socket.join_multicast_v4(
                &std::net::Ipv4Addr::new(239, 255, 42, 99),
                &std::net::Ipv4Addr::UNSPECIFIED,
            );
        }
        socket
            .set_read_timeout(Some(Duration::from_millis(20)))
            .map_err(|source| LiveError::Net {
                what: format!("{url}: socket"),
                source,
            })?;
        let local_addr = socket.local_addr().map_err(|source| LiveError::Net {
            what: format!("{url}: socket"),
            source,
        })?;
        let shared = Arc::new(Mutex::new(Shared {
            status: LiveStatus {
                url: url.text.clone(),
                calibrating: true,
                ..Default::default()
            },
            ..Default::default()
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let start = Instant::now();
        let (sh, st) = (shared.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut buf = vec![0u8; 65536];
            let mut ignored_from: BTreeSet<SocketAddr> = BTreeSet::new();
            let mut pending: Vec<(LiveFrame, f64)> = Vec::new();
            let mut retargeter: Option<Retargeter<'_>> = None;
            let mut last_seq: Option<u64> = None;
            let mut index = 0u64;
            let mut rate_t: Option<f64> = None;
            let mut recorder: Option<Recorder> = None;
            let mut last_stream_t: Option<f64> = None;
            let mut asked: Option<f64> = None;
            while !st.load(Ordering::Relaxed) {
                if let Decoder::Natnet(state) = &decoder {
                    let t = start.elapsed().as_secs_f64();
                    if state.names.is_empty() && asked.is_none_or(|a| t - a > 1.0) {
                        let _ =
                            socket.send_to(&super::natnet::request_model_definitions(), command);
                        asked = Some(t);
                    }
                }
                let got = socket.recv_from(&mut buf);
                let now = start.elapsed().as_secs_f64();
                let Ok((n, src)) = got else {
                    let mut s = sh.lock().unwrap_or_else(|e| e.into_inner());
                    s.status.silent_s = s.last_arrival.map_or(0.0, |t| now - t);
                    continue;
                };
                if from.is_some_and(|f| f != src.ip()) {
                    if ignored_from.insert(src) {
                        eprintln!("odori: ignoring datagrams from {src} (not the --from host)");
                    }
                    sh.lock().unwrap_or_else(|e| e.into_inner()).status.ignored += 1;
                    continue;
                }
                let frame = match decoder.datagram(&buf[..n]) {
                    Ok(Some(f)) => f,
                    Ok(None) => continue,
                    Err(_) => {
                        sh.lock().unwrap_or_else(|e| e.into_inner()).status.garbage += 1;
                        continue;
                    }
                };
                {
                    let mut s = sh.lock().unwrap_or_else(|e| e.into_inner());
                    s.status.frames += 1;
                    if let (Some(a), Some(b)) = (last_seq, frame.seq) {
                        // A counter going back is a restarted sender, not a loss.
                        if b > a + 1 {
                            s.status.lost += b - a - 1;
                        }
                    }
                    if let Some(t) = frame.stream_time_s {
                        // A sender that starts again (its clock going back) gets a new offset.
                        let off = now - t;
                        let restarted = last_stream_t.is_some_and(|l| t + 1e-3 < l);
                        s.status.clock_offset_s = match s.status.clock_offset_s {
                            Some(o) if !restarted => Some(o.min(off)),
                            _ => Some(off),
                        };
                        last_stream_t = Some(t);
                    }
                    if let Some(prev) = rate_t {
                        let dt = (now - prev).max(1e-6);
                        s.status.rate_hz = if s.status.rate_hz == 0.0 {
                            1.0 / dt
                        } else {
                            0.95 * s.status.rate_hz + 0.05 / dt
                        };
                    }
                    rate_t = Some(now);
                    s.last_arrival = Some(now);
                    s.status.silent_s = 0.0;
                }
                last_seq = frame.seq.or(last_seq);
                // Calibrate on the first half second, then solve in order.
                pending.push((frame, now));
                if retargeter.is_none() {
                    let t0 = pending[0].0.stream_time_s.unwrap_or(pending[0].1);
                    let t1 = pending
                        .last()
                        .map(|(f, a)| f.stream_time_s.unwrap_or(*a))
                        .unwrap_or(t0);
                    if t1 - t0 < CALIBRATION_S {
                        continue;
                    }
                    let track = LandmarkTrack {
                        frame_rate: 0.0,
                        frames: pending.iter().map(|(f, _)| f.landmarks.clone()).collect(),
                        preset: "live".into(),
                        sources: Default::default(),
                    };
                    match Retargeter::calibrate(&model, &track) {
                        Ok(r) => {
                            retargeter = Some(r);
                            if let Some(path) = &record {
                                // The stream's own rate over the calibration frames.
                                let rate = ((pending.len() - 1) as f64 / (t1 - t0).max(1e-3))
                                    .round() as f32;
                                match Recorder::create(&model, path, rate.max(1.0)) {
                                    Ok(r) => recorder = Some(r),
                                    Err(e) => {
                                        sh.lock().unwrap_or_else(|e| e.into_inner()).status.error =
                                            Some(format!("{}: cannot record: {e}", path.display()));
                                    }
                                }
                            }
                        }
                        Err(e) => {
                            sh.lock().unwrap_or_else(|e| e.into_inner()).status.error =
                                Some(e.to_string());
                            pending.clear();
                            continue;
                        }
                    }
                }
                let Some(r) = retargeter.as_mut() else {
                    continue;
                };
                for (f, arrived) in pending.drain(..) {
                    let solved = match r.frame(&f.landmarks, index as usize) {
                        Ok(s) => s,
                        Err(e) => {
                            sh.lock().unwrap_or_else(|e| e.into_inner()).status.error =
                                Some(e.to_string());
                            continue;
                        }
                    };
                    index += 1;
                    if let Some(rec) = recorder.as_mut() {
                        if let Err(e) = rec.push(&solved.pose) {
                            sh.lock().unwrap_or_else(|e| e.into_inner()).status.error =
                                Some(e.to_string());
                        }
                    }
                    let mut s = sh.lock().unwrap_or_else(|e| e.into_inner());
                    s.status.calibrating = false;
                    s.shown = Some(Shown {
                        pose: solved.pose,
                        index,
                        seq: f.seq,
                        stream_time_s: f.stream_time_s,
                        arrived_s: arrived,
                    });
                }
            }
            if let Some(rec) = recorder.as_mut() {
                let _ = rec.finish();
            }
        });
        Ok(LiveFeed {
            shared,
            stop,
            start,
            thread: Some(thread),
            local_addr,
        })
    }

    /// Seconds on the receiver's clock.
    pub fn now_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// The newest pose and the stream's state.
    pub fn latest(&self) -> (Option<Shown>, LiveStatus) {
        let mut s = self.shared.lock().unwrap_or_else(|e| e.into_inner());
        let now = self.now_s();
        s.status.silent_s = s.last_arrival.map_or(0.0, |t| now - t);
        (s.shown.clone(), s.status.clone())
    }
}

impl Drop for LiveFeed {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
