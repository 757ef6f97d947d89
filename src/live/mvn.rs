//! Xsens MVN network streaming (MVN real-time network streaming protocol specification,
//! document MV0305P): big-endian datagrams with a 24-byte header — `MXTP`, the message type
//! in two ASCII digits, the sample counter (u32), the datagram counter (u8, bit 7 set on
//! the last datagram of a sample), the item count (u8), the time code (u32, ms), the
//! character ID, body segment, prop and finger-segment counts (u8 each), two reserved
//! bytes and the payload size (u16). Pose type 02 carries per segment its ID (i32), the
//! position (3 × f32, metres) and the orientation quaternion (re, i, j, k, f32), in MVN's
//! Z-up, X-forward, right-handed global frame — odori's own axes, so positions pass through.
//! Type 03 (positions only) is read as well.

use super::{Landmarks, LiveFrame};
use crate::mocap::mapping::Landmark;
use glam::{Quat, Vec3};

use Landmark as L;

const HEADER: usize = 24;

/// MVN's 23 body segments, by ID (1-based).
pub const SEGMENTS: [&str; 23] = [
    "Pelvis",
    "L5",
    "L3",
    "T12",
    "T8",
    "Neck",
    "Head",
    "RightShoulder",
    "RightUpperArm",
    "RightForeArm",
    "RightHand",
    "LeftShoulder",
    "LeftUpperArm",
    "LeftForeArm",
    "LeftHand",
    "RightUpperLeg",
    "RightLowerLeg",
    "RightFoot",
    "RightToe",
    "LeftUpperLeg",
    "LeftLowerLeg",
    "LeftFoot",
    "LeftToe",
];

/// Landmarks at segment origins (the joint a segment hangs from).
const AT_ORIGIN: [(u32, Landmark); 17] = [
    (20, L::LeftHip),
    (16, L::RightHip),
    (21, L::LeftKnee),
    (17, L::RightKnee),
    (22, L::LeftAnkle),
    (18, L::RightAnkle),
    (23, L::LeftToe),
    (19, L::RightToe),
    (4, L::Spine),
    (6, L::Neck),
    (7, L::Head),
    (13, L::LeftShoulder),
    (9, L::RightShoulder),
    (14, L::LeftElbow),
    (10, L::RightElbow),
    (15, L::LeftWrist),
    (11, L::RightWrist),
];

/// The hand tips: the hand segment's origin plus 8 cm along its outward axis (+y for the
/// left hand, −y for the right, as the segment frames lie in MVN's T-pose).
const HAND: f32 = 0.08;

/// Decodes one datagram.
pub fn decode(b: &[u8]) -> Result<Option<LiveFrame>, String> {
    if b.len() < HEADER {
        return Err(format!(
            "{} bytes, shorter than the 24-byte header",
            b.len()
        ));
    }
    if &b[0..4] != b"MXTP" {
        return Err("no MXTP identifier".into());
    }
    let kind = std::str::from_utf8(&b[4..6]).map_err(|_| "message type is not ASCII")?;
    let u32_at = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    let seq = u32_at(6) as u64;
    let time_ms = u32_at(12);
    let segments = b[17] as usize;
    let per = match kind {
        "02" => 32,
        "03" => 16,
        // Other types (Euler, joint angles, metadata…) carry no pose read here.
        k if k.bytes().all(|c| c.is_ascii_digit()) => return Ok(None),
        _ => return Err(format!("message type {kind:?} is not two digits")),
    };
    let items = b[11] as usize;
    let count = if segments > 0 { segments } else { items };
    let need = HEADER + count * per;
    if b.len() < need {
        return Err(format!(
            "{count} segments need {need} bytes, the datagram has {}",
            b.len()
        ));
    }
    let f32_at = |i: usize| f32::from_bits(u32_at(i));
    let mut pos: [Option<(Vec3, Quat)>; 24] = [None; 24];
    for k in 0..count {
        let o = HEADER + k * per;
        let id = u32_at(o);
        let p = Vec3::new(f32_at(o + 4), f32_at(o + 8), f32_at(o + 12));
        let q = if per == 32 {
            Quat::from_xyzw(
                f32_at(o + 20),
                f32_at(o + 24),
                f32_at(o + 28),
                f32_at(o + 16),
            )
        } else {
            Quat::IDENTITY
        };
        if (1..=23).contains(&id) && p.is_finite() && q.is_finite() {
            pos[id as usize] = Some((p, q.normalize()));
        }
    }
    let mut landmarks = Landmarks::new();
    for (id, lm) in AT_ORIGIN {
        if let Some((p, _)) = pos[id as usize] {
            landmarks.insert(lm, p);
        }
    }
    if per == 32 {
        for (id, lm, side) in [(15, L::LeftHandTip, 1.0), (11, L::RightHandTip, -1.0)] {
            if let Some((p, q)) = pos[id] {
                landmarks.insert(lm, p + q * Vec3::new(0.0, side * HAND, 0.0));
            }
        }
    }
    Ok(Some(LiveFrame {
        seq: Some(seq),
        stream_time_s: Some(time_ms as f64 / 1000.0),
        landmarks,
    }))
}

/// Encodes one frame as a type-02 datagram of the 23 segments. Segment positions come from
/// the landmarks (the pelvis at the hips' midpoint, the lumbar and thoracic segments and
/// the shoulders between their neighbours); orientations are the identity except the
/// hands', which point at the hand tips. A segment whose landmarks are missing is NaN.
pub fn encode(seq: u64, time_s: f64, lm: &Landmarks) -> Vec<u8> {
    let get = |l: Landmark| lm.get(&l).copied();
    let mid = |a: Option<Vec3>, b: Option<Vec3>, t: f32| Some(a?.lerp(b?, t));
    let pelvis = mid(get(L::LeftHip), get(L::RightHip), 0.5);
    let spine = get(L::Spine);
    let neck = get(L::Neck);
    let seg: [Option<Vec3>; 23] = [
        pelvis,
        mid(pelvis, spine, 1.0 / 3.0),
        mid(pelvis, spine, 2.0 / 3.0),
        spine,
        mid(spine, neck, 0.5),
        neck,
        get(L::Head),
        mid(neck, get(L::RightShoulder), 0.5),
        get(L::RightShoulder),
        get(L::RightElbow),
        get(L::RightWrist),
        mid(neck, get(L::LeftShoulder), 0.5),
        get(L::LeftShoulder),
        get(L::LeftElbow),
        get(L::LeftWrist),
        get(L::RightHip),
        get(L::RightKnee),
        get(L::RightAnkle),
        get(L::RightToe),
        get(L::LeftHip),
        get(L::LeftKnee),
        get(L::LeftAnkle),
        get(L::LeftToe),
    ];
    let hand = |wrist: Option<Vec3>, tip: Option<Vec3>, side: f32| match (wrist, tip) {
        (Some(w), Some(t)) => {
            Quat::from_rotation_arc(Vec3::Y * side, (t - w).normalize_or(Vec3::Y * side))
        }
        _ => Quat::IDENTITY,
    };
    let mut out = Vec::with_capacity(HEADER + 23 * 32);
    out.extend_from_slice(b"MXTP02");
    out.extend_from_slice(&(seq as u32).to_be_bytes());
    out.push(0x80); // one datagram per sample: this is the last
    out.push(23);
    out.extend_from_slice(&((time_s * 1000.0).round().max(0.0) as u32).to_be_bytes());
    out.extend_from_slice(&[0, 23, 0, 0, 0, 0]);
    out.extend_from_slice(&((23 * 32) as u16).to_be_bytes());
    for (k, p) in seg.iter().enumerate() {
        let id = k as u32 + 1;
        let p = p.unwrap_or(Vec3::NAN);
        let q = match id {
            15 => hand(get(L::LeftWrist), get(L::LeftHandTip), 1.0),
            11 => hand(get(L::RightWrist), get(L::RightHandTip), -1.0),
            _ => Quat::IDENTITY,
        };
        out.extend_from_slice(&id.to_be_bytes());
        for v in [p.x, p.y, p.z, q.w, q.x, q.y, q.z] {
            out.extend_from_slice(&v.to_be_bytes());
        }
    }
    out
}
