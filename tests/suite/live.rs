//! Live capture: the decoders on what the encoders and garbage give them, and, under Xvfb
//! with lavapipe, `odori play --live` fed by a stream of a real capture — the poses it shows
//! equal the offline retargeting of the same frames, a stopped stream is held and a resumed
//! one resumes, a stray sender and garbage are ignored, and a recording killed midway is a
//! readable file the archive takes.

use crate::common;

use common::Xvfb;
use odori::humanoid::retarget::Retargeter;
use odori::humanoid::Model;
use odori::live::{self, natnet, send, Decoder, Landmarks, LiveFrame, Protocol};
use odori::mocap::mapping::{Landmark, LandmarkTrack};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn real_frames() -> (Vec<Landmarks>, f64) {
    let model = Model::builtin().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/01_01.bvh");
    let loaded = odori::pipeline::load_motion(&model, &path, None).unwrap();
    let (mut frames, rate) = send::landmark_frames(&model, &loaded).unwrap();
    frames.truncate(360); // 3 s
    (frames, rate)
}

fn decode_all(p: Protocol, seq: u64, t: f64, lm: &Landmarks) -> LiveFrame {
    let mut d = Decoder::new(p).unwrap();
    if p == Protocol::Natnet {
        // A receiver has the model definitions from the stream's start.
        assert!(d
            .datagram(&natnet::encode_model_definitions())
            .unwrap()
            .is_none());
    }
    let mut out = None;
    for dg in live::encode(p, seq, t, lm).unwrap() {
        if let Some(f) = d.datagram(&dg).unwrap() {
            out = Some(f);
        }
    }
    out.expect("a frame")
}

#[test]
fn each_codec_carries_the_landmarks() {
    let (frames, _) = real_frames();
    for p in [Protocol::Mvn, Protocol::Vmc, Protocol::Natnet] {
        let mut worst = 0.0f32;
        for (k, lm) in frames.iter().enumerate().step_by(7) {
            let f = decode_all(p, k as u64, k as f64 / 60.0, lm);
            for (l, want) in lm {
                let got = f.landmarks[l];
                let tip = matches!(l, Landmark::LeftHandTip | Landmark::RightHandTip);
                if tip && p == Protocol::Mvn {
                    // MVN has no hand-tip segment: the hand's orientation carries the direction.
                    let w = lm[&if *l == Landmark::LeftHandTip {
                        Landmark::LeftWrist
                    } else {
                        Landmark::RightWrist
                    }];
                    if (*want - w).length() > 1e-4 {
                        let (a, b) = ((got - w).normalize(), (*want - w).normalize());
                        assert!(a.dot(b) > 0.9999, "{p:?} {l:?} direction");
                    }
                } else {
                    worst = worst.max((got - *want).length());
                }
            }
            if p != Protocol::Vmc {
                assert_eq!(f.seq, Some(k as u64));
            }
            assert!((f.stream_time_s.unwrap() - k as f64 / 60.0).abs() < 1e-3);
        }
        assert!(worst < 1e-5, "{p:?}: a landmark moved {worst} m");
    }
}

#[test]
fn garbage_datagrams_are_errors_never_panics() {
    let (frames, _) = real_frames();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for p in [Protocol::Mvn, Protocol::Vmc, Protocol::Natnet] {
        let good = live::encode(p, 3, 0.05, &frames[3]).unwrap().pop().unwrap();
        let good = &good;
        let mut d = Decoder::new(p).unwrap();
        let mut errors = 0;
        for n in 0..4000 {
            let bytes: Vec<u8> = match n % 3 {
                // Random bytes of random length.
                0 => (0..(next() % 1500) as usize)
                    .map(|_| next() as u8)
                    .collect(),
                // A real datagram cut short.
                1 => good[..(next() as usize % good.len())].to_vec(),
                // A real datagram with bytes flipped.
                _ => {
                    let mut b = good.clone();
                    for _ in 0..4 {
                        let i = next() as usize % b.len();
                        b[i] ^= next() as u8;
                    }
                    b
                }
            };
            if d.datagram(&bytes).is_err() {
                errors += 1;
            }
        }
        assert!(
            errors > 1000,
            "{p:?}: only {errors} of 4000 garbage datagrams were refused"
        );
        // And the decoder still reads a good one afterwards.
        let mut d2 = Decoder::new(p).unwrap();
        if p == Protocol::Natnet {
            d2.datagram(&natnet::encode_model_definitions()).unwrap();
        }
        assert!(d2.datagram(good).unwrap().is_some());
    }
}

#[test]
fn urls_name_the_protocol_and_where_to_listen() {
    let u: live::LiveUrl = "mvn://127.0.0.1".parse().unwrap();
    assert_eq!((u.protocol, u.addr.port()), (Protocol::Mvn, 9763));
    let u: live::LiveUrl = "vmc://0.0.0.0:40000".parse().unwrap();
    assert_eq!((u.protocol, u.addr.port()), (Protocol::Vmc, 40000));
    for bad in ["mvn:/x", "osc://1.2.3.4:5", "vmc://no such host:1"] {
        let e = bad.parse::<live::LiveUrl>().unwrap_err().to_string();
        assert!(e.contains(bad) && e.contains("mvn://"), "{e}");
    }
    let u: live::LiveUrl = "natnet://127.0.0.1".parse().unwrap();
    assert_eq!((u.protocol, u.addr.port()), (Protocol::Natnet, 1511));
}

fn player(display: &str, url: &str, extra: &[&str], log: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_odori"))
        .args([
            "play", "--live", url, "--size", "161x91", "--layout", "sbs", "--log",
        ])
        .arg(log)
        .args(extra)
        .env("DISPLAY", display)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("odori runs")
}

fn log_lines(p: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(p)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts `odori play --live URL` on a fresh X display, its log in `dir`, and waits for its
/// window. The `Xvfb` must live as long as the player.
fn live_player(dir: &Path, url: &str, extra: &[&str]) -> (Xvfb, PathBuf, Child) {
    let x = Xvfb::start();
    let log = dir.join("play.jsonl");
    let mut child = player(&x.1, url, extra, &log);
    wait_for_window(&log, &mut child);
    (x, log, child)
}

/// Waits until the player's log has a line (the window is up and presenting).
fn wait_for_window(log: &Path, child: &mut Child) {
    for _ in 0..600 {
        if !log_lines(log).is_empty() {
            return;
        }
        if let Ok(Some(s)) = child.try_wait() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read;
                let _ = e.read_to_string(&mut err);
            }
            panic!("the player exited ({s}): {err}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!("the player did not present a frame in 30 s");
}

/// The poses the receiver must solve for the frames sent, in order: the same codec, the
/// same calibration rule (the first half second of stream time), the offline retargeter.
fn offline(model: &Model, decoded: &[LiveFrame]) -> Vec<Vec<f32>> {
    let t0 = decoded[0].stream_time_s.unwrap();
    let n = decoded
        .iter()
        .position(|f| f.stream_time_s.unwrap() - t0 >= live::receiver::CALIBRATION_S)
        .unwrap()
        + 1;
    let track = LandmarkTrack {
        frame_rate: 0.0,
        frames: decoded[..n].iter().map(|f| f.landmarks.clone()).collect(),
        preset: "live".into(),
        sources: Default::default(),
    };
    let mut r = Retargeter::calibrate(model, &track).unwrap();
    decoded
        .iter()
        .enumerate()
        .map(|(i, f)| r.frame(&f.landmarks, i).unwrap().pose.angles)
        .collect()
}

/// Checks every logged present against the offline poses; returns (presents compared,
/// distinct frames shown).
fn compare(log: &[serde_json::Value], want: &[Vec<f32>]) -> (usize, usize) {
    let mut shown = std::collections::BTreeSet::new();
    let mut compared = 0;
    for l in log {
        let live = &l["live"];
        let Some(i) = live["index"].as_u64() else {
            continue;
        };
        let got: Vec<f64> = live["angles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let w = &want[i as usize - 1];
        let diff = got
            .iter()
            .zip(w)
            .map(|(a, b)| (a - *b as f64).abs())
            .fold(0.0, f64::max);
        assert!(
            diff < 1e-4,
            "present {}: frame {i} differs from offline by {diff} rad",
            l["present"]
        );
        compared += 1;
        shown.insert(i);
    }
    (compared, shown.len())
}

#[test]
fn mvn_stream_shows_the_offline_poses_and_survives_a_pause() {
    let model = Model::builtin().unwrap();
    let (frames, source_rate) = real_frames();
    let dir = tmp("live-mvn");
    let port = 39763;
    let (_x, log, mut child) = live_player(
        &dir,
        &format!("mvn://127.0.0.1:{port}"),
        &["--quit-after", "100000"],
    );
    let to = format!("127.0.0.1:{port}").parse().unwrap();
    let stop = AtomicBool::new(false);
    let (a, b) = (&frames[..240], &frames[240..]);
    send::send(Protocol::Mvn, to, a, source_rate, 60.0, false, &stop).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let paused = log_lines(&log);
    send::send(Protocol::Mvn, to, b, source_rate, 60.0, false, &stop).unwrap();
    std::thread::sleep(Duration::from_millis(700));
    let _ = child.kill();
    let _ = child.wait();
    // What was sent, decoded by the same codec: part A (2 s at 60 Hz), then part B.
    let mut decoded = Vec::new();
    for (part, n) in [(a, 120u64), (b, 60)] {
        for k in 0..n {
            let lm = &part[send::schedule(part.len(), source_rate, 60.0, k)];
            decoded.push(decode_all(Protocol::Mvn, k, k as f64 / 60.0, lm));
        }
    }
    let want = offline(&model, &decoded);
    let lines = log_lines(&log);
    let (compared, distinct) = compare(&lines, &want);
    assert!(
        compared > 30 && distinct > 20,
        "{compared} presents, {distinct} frames shown"
    );
    // Held while stopped, and resumed after.
    let held: Vec<&serde_json::Value> = paused
        .iter()
        .filter(|l| l["live"]["stopped"] == true)
        .collect();
    assert!(!held.is_empty(), "the pause was never reported");
    let before = held[0]["live"]["index"].as_u64().unwrap();
    assert!(
        held.iter()
            .all(|l| l["live"]["index"].as_u64() == Some(before)),
        "the last pose is held"
    );
    let resumed = lines.iter().any(|l| {
        l["live"]["index"].as_u64().unwrap_or(0) > before && l["live"]["stopped"] == false
    });
    assert!(resumed, "the stream did not resume");
    let last = lines.last().unwrap();
    let status = &last["live"]["status"];
    assert_eq!(status["lost"], 0, "{status}");
    assert_eq!(status["garbage"], 0);
    // Latency is measured from the stream's timestamps.
    // While the stream runs (a held pose's age is not latency).
    let mut lat: Vec<f64> = lines
        .iter()
        .filter(|l| l["live"]["stopped"] == false)
        .filter_map(|l| l["live"]["latency_s"].as_f64())
        .collect();
    lat.sort_by(f64::total_cmp);
    assert!(!lat.is_empty());
    eprintln!(
        "motion-to-photon on lavapipe: median {:.1} ms, 95th pct {:.1} ms over {} presents",
        lat[lat.len() / 2] * 1e3,
        lat[lat.len() * 95 / 100] * 1e3,
        lat.len()
    );
}

#[test]
fn vmc_stream_ignores_a_stray_sender_and_garbage() {
    let model = Model::builtin().unwrap();
    let (frames, source_rate) = real_frames();
    let dir = tmp("live-vmc");
    let port = 39764;
    let (_x, log, mut child) = live_player(
        &dir,
        &format!("vmc://127.0.0.1:{port}"),
        &["--from", "127.0.0.1", "--quit-after", "100000"],
    );
    // A stray sender on the same network (another loopback address) and garbage.
    let stray = UdpSocket::bind("127.0.0.2:0").unwrap();
    let noise = UdpSocket::bind("127.0.0.1:0").unwrap();
    let far: Landmarks = frames[0]
        .iter()
        .map(|(k, p)| (*k, *p + glam::Vec3::new(5.0, 0.0, 0.0)))
        .collect();
    let to: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let stop = AtomicBool::new(false);
    let sender = {
        let frames = frames[..240].to_vec();
        std::thread::spawn(move || {
            send::send(
                Protocol::Vmc,
                to,
                &frames,
                source_rate,
                60.0,
                false,
                &AtomicBool::new(false),
            )
        })
    };
    for k in 0..40 {
        stray
            .send_to(
                &live::encode(Protocol::Vmc, k, k as f64 / 60.0, &far).unwrap()[0],
                to,
            )
            .unwrap();
        noise.send_to(b"\x07\x01 not OSC at all", to).unwrap();
        std::thread::sleep(Duration::from_millis(25));
    }
    sender.join().unwrap().unwrap();
    let _ = stop;
    std::thread::sleep(Duration::from_millis(500));
    let _ = child.kill();
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("ignoring datagrams from 127.0.0.2"),
        "{stderr}"
    );
    let decoded: Vec<LiveFrame> = (0..120u64)
        .map(|k| {
            decode_all(
                Protocol::Vmc,
                k,
                k as f64 / 60.0,
                &frames[..240][send::schedule(240, source_rate, 60.0, k)],
            )
        })
        .collect();
    let want = offline(&model, &decoded);
    let lines = log_lines(&log);
    let (compared, distinct) = compare(&lines, &want);
    assert!(
        compared > 30 && distinct > 20,
        "{compared} presents, {distinct} frames shown"
    );
    let status = &lines.last().unwrap()["live"]["status"];
    assert!(status["ignored"].as_u64().unwrap() >= 40, "{status}");
    assert!(status["garbage"].as_u64().unwrap() >= 40, "{status}");
}

#[test]
fn a_recording_killed_midway_is_readable_and_archived() {
    let (frames, source_rate) = real_frames();
    let dir = tmp("live-record");
    let rec = dir.join("performance.bvh");
    let port = 39765;
    let (_x, _log, mut child) = live_player(
        &dir,
        &format!("mvn://127.0.0.1:{port}"),
        &["--record", rec.to_str().unwrap(), "--quit-after", "100000"],
    );
    let to = format!("127.0.0.1:{port}").parse().unwrap();
    let sender = std::thread::spawn(move || {
        send::send(
            Protocol::Mvn,
            to,
            &frames,
            source_rate,
            60.0,
            false,
            &AtomicBool::new(false),
        )
    });
    std::thread::sleep(Duration::from_millis(1800));
    let _ = child.kill(); // SIGKILL, mid-stream
    let _ = child.wait();
    sender.join().unwrap().unwrap();
    let model = Model::builtin().unwrap();
    let back = odori::pipeline::load_motion(&model, &rec, None).unwrap();
    assert!(
        back.report.is_none(),
        "the recording is the humanoid's own BVH"
    );
    assert!(
        back.motion.len() > 20,
        "{} frames recorded",
        back.motion.len()
    );
    let archive = dir.join("archive");
    let (ok, text) = common::odori_on(None, &["archive", "init", archive.to_str().unwrap()]);
    assert!(ok, "{text}");
    let (ok, text) = common::odori_on(
        None,
        &[
            "archive",
            "add",
            archive.to_str().unwrap(),
            rec.to_str().unwrap(),
        ],
    );
    assert!(ok, "{text}");
}

fn recorded(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/natnet")
            .join(name),
    )
    .unwrap()
}

#[test]
fn natnet_packets_recorded_from_motive_read_as_its_sample_client_reads_them() {
    // Values from the python_natnet project's tests, checked there against NaturalPoint's
    // SampleClient on the same packets (tests/data/natnet/LICENSE).
    let v3 = natnet::Version(3, 0);
    let frame_bytes = recorded("mocapframe_packet_v3.bin");
    let (id, payload) = natnet::message(&frame_bytes).unwrap();
    assert_eq!(id, natnet::NAT_FRAMEOFDATA);
    let f = natnet::frame(payload, v3).unwrap();
    assert_eq!(f.frame_number, 162734);
    assert!(f.markersets.is_empty() && f.skeletons.is_empty());
    assert_eq!(f.rigid_bodies.len(), 1);
    let b = &f.rigid_bodies[0];
    assert_eq!(b.id, 2);
    let close = |a: f32, b: f32| (a - b).abs() < 1e-6;
    assert!(close(b.position.x, 0.1744466) && close(b.position.y, 1.4471314));
    assert!(close(b.position.z, -0.734_304));
    let q = b.orientation;
    assert!(close(q.x, -0.05459423) && close(q.y, 0.5099482));
    assert!(close(q.z, 0.04370357) && close(q.w, -0.8573577));
    assert!(close(b.mean_error, 0.0005152203));
    assert_eq!(f.labelled.len(), 6);
    let m0 = &f.labelled[0];
    assert_eq!((m0.model_id, m0.marker_id, m0.params), (2, 1, 10));
    assert!(close(m0.position.x, 0.1272162) && close(m0.size, 0.02143982));
    assert!(close(m0.residual, 0.0002074828));
    let m5 = &f.labelled[5];
    assert_eq!((m5.model_id, m5.marker_id, m5.params), (0, 50007, 18));
    assert!((f.timestamp - 1356.117).abs() < 1e-3);
    assert_eq!(
        (f.camera_mid_exposure, f.camera_data_received, f.transmit),
        (1416497730518, 1416497745808, 1416497748722)
    );
    let occluded_bytes = recorded("mocapframe_packet_occluded_v3.bin");
    let (_, payload) = natnet::message(&occluded_bytes).unwrap();
    assert!(natnet::frame(payload, v3).is_ok());
    let modeldef_bytes = recorded("modeldef_packet_v3.bin");
    let (id, payload) = natnet::message(&modeldef_bytes).unwrap();
    assert_eq!(id, natnet::NAT_MODELDEF);
    let defs = natnet::model_definitions(payload, v3).unwrap();
    assert_eq!(defs.len(), 3);
    assert!(
        matches!(&defs[0], natnet::Description::RigidBody { name, id: 2, parent: -1, .. } if name == "RaceQuad")
    );
    let want: Vec<String> = (1..=5).map(|i| format!("Marker{i}")).collect();
    assert!(
        matches!(&defs[1], natnet::Description::MarkerSet { name, markers } if name == "RaceQuad" && *markers == want)
    );
    assert!(matches!(&defs[2], natnet::Description::MarkerSet { name, .. } if name == "all"));
    let mut state = natnet::State::default();
    assert!(state
        .datagram(&recorded("serverinfo_packet_v3.bin"))
        .unwrap()
        .is_none());
    assert_eq!(state.version, Some(natnet::Version(3, 0)));
    // Every cut of a recorded packet is an error or nothing, never a panic.
    for name in [
        "mocapframe_packet_v3.bin",
        "modeldef_packet_v3.bin",
        "serverinfo_packet_v3.bin",
    ] {
        let full = recorded(name);
        for n in 0..full.len() {
            let mut st = natnet::State::default();
            let _ = st.datagram(&full[..n]);
        }
    }
}

#[test]
fn natnet_stream_shows_the_offline_poses() {
    let model = Model::builtin().unwrap();
    let (frames, source_rate) = real_frames();
    let dir = tmp("live-natnet");
    let port = 39767;
    let (_x, log, mut child) = live_player(
        &dir,
        &format!("natnet://127.0.0.1:{port}"),
        &["--quit-after", "100000"],
    );
    let to = format!("127.0.0.1:{port}").parse().unwrap();
    let part = &frames[..240];
    send::send(
        Protocol::Natnet,
        to,
        part,
        source_rate,
        60.0,
        false,
        &AtomicBool::new(false),
    )
    .unwrap();
    std::thread::sleep(Duration::from_millis(400));
    let _ = child.kill();
    let _ = child.wait();
    let decoded: Vec<LiveFrame> = (0..120u64)
        .map(|k| {
            let lm = &part[send::schedule(240, source_rate, 60.0, k)];
            decode_all(Protocol::Natnet, k, k as f64 / 60.0, lm)
        })
        .collect();
    let want = offline(&model, &decoded);
    let lines = log_lines(&log);
    let (compared, distinct) = compare(&lines, &want);
    assert!(
        compared > 30 && distinct > 20,
        "{compared} presents, {distinct} frames shown"
    );
    let status = &lines.last().unwrap()["live"]["status"];
    assert_eq!(status["lost"], 0, "{status}");
}

#[test]
fn a_session_file_names_the_stream() {
    let x = Xvfb::start();
    let dir = tmp("live-session");
    let session = dir.join("stage.toml");
    std::fs::write(
        &session,
        "[stereo]\nlayout = \"tb\"\n\n[live]\nurl = \"vmc://127.0.0.1:39769\"\nfrom = \"127.0.0.1\"\nrecord = \"tonight.bvh\"\n",
    )
    .unwrap();
    let log = dir.join("play.jsonl");
    let (ok, text) = common::odori_on(
        Some(&x.1),
        &[
            "play",
            "--session",
            session.to_str().unwrap(),
            "--size",
            "161x181",
            "--quit-after",
            "20",
            "--log",
            log.to_str().unwrap(),
        ],
    );
    assert!(ok, "{text}");
    assert!(
        text.contains("listening for vmc on 127.0.0.1:39769, from 127.0.0.1 only"),
        "{text}"
    );
    let lines = log_lines(&log);
    assert_eq!(lines.len(), 20);
    let last = lines.last().unwrap();
    assert_eq!(last["layout"], "tb");
    assert_eq!(last["live"]["status"]["url"], "vmc://127.0.0.1:39769");
    assert_eq!(last["live"]["status"]["frames"], 0, "nothing was sent");
}
