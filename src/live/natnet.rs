//! OptiTrack Motive's NatNet stream (NatNet SDK, "PacketClient" direct depacketization):
//! little-endian messages of a u16 message ID and a u16 payload size. The frame of data
//! (ID 7) holds the named marker sets, unlabelled markers, rigid bodies, skeletons and
//! labelled markers, the timecode and the frame's timestamp (seconds, f64); the model
//! definitions (ID 5, answer to request 4) name each marker set's markers. NatNet 3.x and
//! 4.0 share this layout; 4.1 adds a byte count after each section's count, which is read
//! when the server info (ID 1) says 4.1 or later. Checked on packets recorded from Motive
//! 2.x (NatNet 3.0) in the `python_natnet` project's test data.
//!
//! Bodies come in as marker sets: the markers of each set (other than Motive's `all`) are
//! labelled `SET_MARKER` and mapped by the marker-set rules of `marker_map`, so a Motive
//! skeleton asset's markers (Baseline, Conventional…) or joint-centre markers (`LHJC`…)
//! reach the same landmarks as a C3D would. Motive's frame is Y up, metres; odori's axes
//! are taken at this edge: odori (x, y, z) = Motive (z, x, y).

use super::{Landmarks, LiveFrame};
use crate::mocap::{mapping, MarkerClip, PointKind};
use glam::{Quat, Vec3};
use std::collections::BTreeMap;

pub const NAT_CONNECT: u16 = 0;
pub const NAT_SERVERINFO: u16 = 1;
pub const NAT_REQUEST_MODELDEF: u16 = 4;
pub const NAT_MODELDEF: u16 = 5;
pub const NAT_FRAMEOFDATA: u16 = 7;

/// Bounds-checked little-endian reading.
struct Reader<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .i
            .checked_add(n)
            .filter(|e| *e <= self.b.len())
            .ok_or_else(|| {
                format!(
                    "needs {n} bytes at offset {}, the message has {}",
                    self.i,
                    self.b.len()
                )
            })?;
        let s = &self.b[self.i..end];
        self.i = end;
        Ok(s)
    }
    fn u16(&mut self) -> Result<u16, String> {
        let s = self.take(2)?;
        Ok(u16::from_le_bytes([s[0], s[1]]))
    }
    fn i16(&mut self) -> Result<i16, String> {
        Ok(self.u16()? as i16)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(self.u32()? as i32)
    }
    fn f32(&mut self) -> Result<f32, String> {
        Ok(f32::from_bits(self.u32()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        let s = self.take(8)?;
        Ok(f64::from_le_bytes(s.try_into().expect("8 bytes")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let s = self.take(8)?;
        Ok(u64::from_le_bytes(s.try_into().expect("8 bytes")))
    }
    fn vec3(&mut self) -> Result<Vec3, String> {
        Ok(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }
    fn cstr(&mut self) -> Result<String, String> {
        let rest = &self.b[self.i.min(self.b.len())..];
        let n = rest
            .iter()
            .position(|&c| c == 0)
            .ok_or("a name without its terminating NUL")?;
        let s = String::from_utf8_lossy(&rest[..n]).into_owned();
        self.i += n + 1;
        Ok(s)
    }
    /// A count, refused when it could not fit in what is left (garbage, not an allocation).
    fn count(&mut self, min_each: usize) -> Result<usize, String> {
        let n = self.u32()? as usize;
        if n.saturating_mul(min_each.max(1)) > self.b.len().saturating_sub(self.i) {
            return Err(format!(
                "a count of {n} at offset {} exceeds the message",
                self.i - 4
            ));
        }
        Ok(n)
    }
}

/// NatNet version (major, minor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Version(pub u8, pub u8);

#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    pub id: u32,
    pub position: Vec3,
    /// (x, y, z, w) as sent.
    pub orientation: Quat,
    pub mean_error: f32,
    pub params: i16,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LabelledMarker {
    pub model_id: u16,
    pub marker_id: u16,
    pub position: Vec3,
    pub size: f32,
    pub params: i16,
    pub residual: f32,
}

/// A frame of data, in Motive's axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub frame_number: u32,
    pub markersets: Vec<(String, Vec<Vec3>)>,
    pub unlabelled: Vec<Vec3>,
    pub rigid_bodies: Vec<RigidBody>,
    pub skeletons: Vec<(u32, Vec<RigidBody>)>,
    pub labelled: Vec<LabelledMarker>,
    pub timecode: u32,
    pub timecode_subframe: u32,
    pub timestamp: f64,
    pub camera_mid_exposure: u64,
    pub camera_data_received: u64,
    pub transmit: u64,
}

/// Splits a message into its ID and payload.
pub fn message(b: &[u8]) -> Result<(u16, &[u8]), String> {
    if b.len() < 4 {
        return Err(format!("{} bytes, shorter than the 4-byte header", b.len()));
    }
    let id = u16::from_le_bytes([b[0], b[1]]);
    let size = u16::from_le_bytes([b[2], b[3]]) as usize;
    let payload = b.get(4..4 + size).ok_or_else(|| {
        format!(
            "message {id} declares {size} payload bytes, the datagram has {}",
            b.len() - 4
        )
    })?;
    Ok((id, payload))
}

fn rigid_body(r: &mut Reader<'_>) -> Result<RigidBody, String> {
    Ok(RigidBody {
        id: r.u32()?,
        position: r.vec3()?,
        orientation: Quat::from_xyzw(r.f32()?, r.f32()?, r.f32()?, r.f32()?),
        mean_error: r.f32()?,
        params: r.i16()?,
    })
}

/// Parses a frame-of-data payload.
pub fn frame(payload: &[u8], v: Version) -> Result<Frame, String> {
    let mut r = Reader { b: payload, i: 0 };
    let sized = v >= Version(4, 1);
    let section = |r: &mut Reader<'_>, min: usize| -> Result<usize, String> {
        let n = r.count(min)?;
        if sized {
            r.u32()?; // the section's byte count
        }
        Ok(n)
    };
    let frame_number = r.u32()?;
    let mut markersets = Vec::new();
    for _ in 0..section(&mut r, 5)? {
        let name = r.cstr()?;
        let n = r.count(12)?;
        let pts = (0..n).map(|_| r.vec3()).collect::<Result<Vec<_>, _>>()?;
        markersets.push((name, pts));
    }
    let n = section(&mut r, 12)?;
    let unlabelled = (0..n).map(|_| r.vec3()).collect::<Result<Vec<_>, _>>()?;
    let n = section(&mut r, 38)?;
    let rigid_bodies = (0..n)
        .map(|_| rigid_body(&mut r))
        .collect::<Result<Vec<_>, _>>()?;
    let mut skeletons = Vec::new();
    for _ in 0..section(&mut r, 8)? {
        let id = r.u32()?;
        let n = r.count(38)?;
        skeletons.push((
            id,
            (0..n)
                .map(|_| rigid_body(&mut r))
                .collect::<Result<Vec<_>, _>>()?,
        ));
    }
    let mut labelled = Vec::new();
    for _ in 0..section(&mut r, 26)? {
        let marker_id = r.u16()?;
        let model_id = r.u16()?;
        labelled.push(LabelledMarker {
            model_id,
            marker_id,
            position: r.vec3()?,
            size: r.f32()?,
            params: r.i16()?,
            residual: r.f32()?,
        });
    }
    // Force plates and devices: per item an ID and channels of frames of floats.
    for _ in 0..2 {
        for _ in 0..section(&mut r, 8)? {
            r.u32()?;
            for _ in 0..r.count(4)? {
                let frames = r.count(4)?;
                r.take(4 * frames)?;
            }
        }
    }
    let timecode = r.u32()?;
    let timecode_subframe = r.u32()?;
    let timestamp = r.f64()?;
    let (camera_mid_exposure, camera_data_received, transmit) = (r.u64()?, r.u64()?, r.u64()?);
    Ok(Frame {
        frame_number,
        markersets,
        unlabelled,
        rigid_bodies,
        skeletons,
        labelled,
        timecode,
        timecode_subframe,
        timestamp,
        camera_mid_exposure,
        camera_data_received,
        transmit,
    })
}

/// One model definition.
#[derive(Debug, Clone, PartialEq)]
pub enum Description {
    MarkerSet {
        name: String,
        markers: Vec<String>,
    },
    RigidBody {
        name: String,
        id: i32,
        parent: i32,
        offset: Vec3,
    },
    Skeleton {
        name: String,
        id: i32,
        bones: Vec<(String, i32, i32, Vec3)>,
    },
}

fn rigid_body_description(
    r: &mut Reader<'_>,
    v: Version,
    with_markers: bool,
) -> Result<(String, i32, i32, Vec3), String> {
    let name = r.cstr()?;
    let (id, parent, offset) = (r.i32()?, r.i32()?, r.vec3()?);
    if with_markers {
        let n = r.count(16)?;
        r.take(16 * n)?; // marker offsets and required active labels
        if v >= Version(4, 0) {
            for _ in 0..n {
                r.cstr()?;
            }
        }
    }
    Ok((name, id, parent, offset))
}

/// Parses a model-definitions payload; definitions of other kinds (force plates, devices,
/// cameras) end the list, since only the body's are needed.
pub fn model_definitions(payload: &[u8], v: Version) -> Result<Vec<Description>, String> {
    let mut r = Reader { b: payload, i: 0 };
    let n = r.count(4)?;
    let mut out = Vec::new();
    for _ in 0..n {
        let kind = r.i32()?;
        if v >= Version(4, 1) {
            r.u32()?; // the description's byte count
        }
        match kind {
            0 => {
                let name = r.cstr()?;
                let m = r.count(1)?;
                let markers = (0..m).map(|_| r.cstr()).collect::<Result<Vec<_>, _>>()?;
                out.push(Description::MarkerSet { name, markers });
            }
            1 => {
                let (name, id, parent, offset) =
                    rigid_body_description(&mut r, v, v >= Version(3, 0))?;
                out.push(Description::RigidBody {
                    name,
                    id,
                    parent,
                    offset,
                });
            }
            2 => {
                let name = r.cstr()?;
                let id = r.i32()?;
                let k = r.count(4)?;
                let bones = (0..k)
                    .map(|_| rigid_body_description(&mut r, v, v >= Version(3, 0)))
                    .collect::<Result<Vec<_>, _>>()?;
                out.push(Description::Skeleton { name, id, bones });
            }
            _ => break,
        }
    }
    Ok(out)
}

/// Motive Y up → odori Z up.
pub fn to_odori(p: Vec3) -> Vec3 {
    Vec3::new(p.z, p.x, p.y)
}

pub fn to_motive(p: Vec3) -> Vec3 {
    Vec3::new(p.y, p.z, p.x)
}

/// What a NatNet receiver keeps between datagrams: the server's version and the names of
/// each marker set's markers.
#[derive(Debug, Default)]
pub struct State {
    pub version: Option<Version>,
    pub names: BTreeMap<String, Vec<String>>,
}

impl State {
    /// Decodes one datagram: server info and model definitions update the state, a frame
    /// becomes landmarks once its marker sets are named.
    pub fn datagram(&mut self, b: &[u8]) -> Result<Option<LiveFrame>, String> {
        let (id, payload) = message(b)?;
        let v = self.version.unwrap_or(Version(3, 0));
        match id {
            NAT_SERVERINFO => {
                // Sending app name (256), its version (4), its NatNet version (4).
                let nv = payload.get(260..262).ok_or("server info too short")?;
                self.version = Some(Version(nv[0], nv[1]));
                Ok(None)
            }
            NAT_MODELDEF => {
                for d in model_definitions(payload, v)? {
                    if let Description::MarkerSet { name, markers } = d {
                        self.names.insert(name, markers);
                    }
                }
                Ok(None)
            }
            NAT_FRAMEOFDATA => {
                let f = frame(payload, v)?;
                Ok(self.landmarks(&f).map(|landmarks| LiveFrame {
                    seq: Some(f.frame_number as u64),
                    stream_time_s: Some(f.timestamp),
                    landmarks,
                }))
            }
            _ => Ok(None),
        }
    }

    /// The frame's named markers through the marker-set rules; `None` until names are known.
    fn landmarks(&self, f: &Frame) -> Option<Landmarks> {
        let mut labels = Vec::new();
        let mut points = Vec::new();
        for (set, pts) in &f.markersets {
            if set.eq_ignore_ascii_case("all") {
                continue;
            }
            let names = self.names.get(set)?;
            for (n, p) in names.iter().zip(pts) {
                labels.push(format!("{set}_{n}"));
                points.push(to_odori(*p));
            }
        }
        if labels.is_empty() {
            return None;
        }
        // Motive sends a marker it does not see as (0, 0, 0).
        let seen: Vec<bool> = points
            .iter()
            .map(|p| p.is_finite() && *p != Vec3::ZERO)
            .collect();
        let never_seen = (0..seen.len()).filter(|&i| !seen[i]).collect();
        let measured = vec![seen];
        let clip = MarkerClip {
            source: "natnet".into(),
            kinds: vec![PointKind::Marker; labels.len()],
            labels,
            frame_rate: 1.0,
            frames: vec![points],
            measured,
            gaps: Vec::new(),
            never_seen,
            fill_method: "",
            residuals: None,
            conversions: Vec::new(),
            warnings: Vec::new(),
        };
        mapping::marker_landmarks(&clip, None).ok()?.frames.pop()
    }
}

/// The markers the sender names, each a landmark's own point: joint centres as the
/// Conventional Gait Model writes them (`LHJC`…), and the single markers the rules take.
pub const SENDER_MARKERS: [(&str, mapping::Landmark); 22] = {
    use mapping::Landmark as L;
    [
        ("LHJC", L::LeftHip),
        ("RHJC", L::RightHip),
        ("LKJC", L::LeftKnee),
        ("RKJC", L::RightKnee),
        ("LAJC", L::LeftAnkle),
        ("RAJC", L::RightAnkle),
        ("LTOE", L::LeftToe),
        ("RTOE", L::RightToe),
        ("T10", L::Spine),
        ("C7", L::Neck),
        ("LFHD", L::Head),
        ("RFHD", L::Head),
        ("LBHD", L::Head),
        ("RBHD", L::Head),
        ("LSJC", L::LeftShoulder),
        ("RSJC", L::RightShoulder),
        ("LEJC", L::LeftElbow),
        ("REJC", L::RightElbow),
        ("LWJC", L::LeftWrist),
        ("RWJC", L::RightWrist),
        ("LFIN", L::LeftHandTip),
        ("RFIN", L::RightHandTip),
    ]
};

fn header(id: u16, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(4 + payload.len());
    out.extend_from_slice(&id.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u16).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// The sender's model definitions: one marker set, `odori`, of [`SENDER_MARKERS`].
pub fn encode_model_definitions() -> Vec<u8> {
    let mut p = Vec::new();
    p.extend_from_slice(&1u32.to_le_bytes());
    p.extend_from_slice(&0i32.to_le_bytes());
    p.extend_from_slice(b"odori\0");
    let names = &SENDER_MARKERS;
    p.extend_from_slice(&(names.len() as u32).to_le_bytes());
    for (n, _) in names {
        p.extend_from_slice(n.as_bytes());
        p.push(0);
    }
    header(NAT_MODELDEF, &p)
}

/// One frame of data (NatNet 3.0 layout) with the `odori` marker set; missing landmarks are
/// sent as (0, 0, 0), Motive's "not seen".
pub fn encode_frame(seq: u64, time_s: f64, lm: &Landmarks) -> Vec<u8> {
    let mut p = Vec::new();
    let u32s = |p: &mut Vec<u8>, v: u32| p.extend_from_slice(&v.to_le_bytes());
    u32s(&mut p, seq as u32);
    u32s(&mut p, 1);
    p.extend_from_slice(b"odori\0");
    let names = &SENDER_MARKERS;
    u32s(&mut p, names.len() as u32);
    for (_, l) in names {
        let m = lm.get(l).map_or(Vec3::ZERO, |v| to_motive(*v));
        for c in [m.x, m.y, m.z] {
            p.extend_from_slice(&c.to_le_bytes());
        }
    }
    for _ in 0..6 {
        u32s(&mut p, 0); // unlabelled, rigid bodies, skeletons, labelled, force plates, devices
    }
    u32s(&mut p, 0); // timecode
    u32s(&mut p, 0); // subframe
    p.extend_from_slice(&time_s.to_le_bytes());
    for _ in 0..3 {
        p.extend_from_slice(&0u64.to_le_bytes());
    }
    p.extend_from_slice(&0i16.to_le_bytes()); // params
    p.extend_from_slice(&0i32.to_le_bytes()); // end of data
    header(NAT_FRAMEOFDATA, &p)
}

/// A client's request for the model definitions.
pub fn request_model_definitions() -> Vec<u8> {
    header(NAT_REQUEST_MODELDEF, &[])
}
