//! The VMC protocol (Virtual Motion Capture, protocol.vmc.info) over OSC, through the
//! `rosc` crate: `/VMC/Ext/Root/Pos` and `/VMC/Ext/Bone/Pos` carry a name, a position and a
//! quaternion (x, y, z, w) per Unity humanoid bone, each *local* to its parent bone, in
//! Unity's left-handed Y-up frame (x right, z forward); `/VMC/Ext/T` the sender's time in
//! seconds; `/VMC/Ext/OK` ends a frame. The bones are chained here (forward kinematics in
//! Unity's frame) and turned into odori's axes once: odori (x forward, y left, z up) =
//! Unity (z, −x, y).

use super::{Landmarks, LiveFrame};
use crate::mocap::mapping::Landmark;
use glam::{Quat, Vec3};
use rosc::{OscMessage, OscPacket, OscType};
use std::collections::BTreeMap;

use Landmark as L;

/// Unity humanoid bones odori reads, with their parent (`Root` for the hips).
const BONES: [(&str, &str); 24] = [
    ("Hips", "Root"),
    ("Spine", "Hips"),
    ("Chest", "Spine"),
    ("UpperChest", "Chest"),
    ("Neck", "UpperChest"),
    ("Head", "Neck"),
    ("LeftShoulder", "UpperChest"),
    ("LeftUpperArm", "LeftShoulder"),
    ("LeftLowerArm", "LeftUpperArm"),
    ("LeftHand", "LeftLowerArm"),
    ("LeftMiddleProximal", "LeftHand"),
    ("RightShoulder", "UpperChest"),
    ("RightUpperArm", "RightShoulder"),
    ("RightLowerArm", "RightUpperArm"),
    ("RightHand", "RightLowerArm"),
    ("RightMiddleProximal", "RightHand"),
    ("LeftUpperLeg", "Hips"),
    ("LeftLowerLeg", "LeftUpperLeg"),
    ("LeftFoot", "LeftLowerLeg"),
    ("LeftToes", "LeftFoot"),
    ("RightUpperLeg", "Hips"),
    ("RightLowerLeg", "RightUpperLeg"),
    ("RightFoot", "RightLowerLeg"),
    ("RightToes", "RightFoot"),
];

const LANDMARKS: [(&str, Landmark); 19] = [
    ("LeftUpperLeg", L::LeftHip),
    ("RightUpperLeg", L::RightHip),
    ("LeftLowerLeg", L::LeftKnee),
    ("RightLowerLeg", L::RightKnee),
    ("LeftFoot", L::LeftAnkle),
    ("RightFoot", L::RightAnkle),
    ("LeftToes", L::LeftToe),
    ("RightToes", L::RightToe),
    ("Spine", L::Spine),
    ("Neck", L::Neck),
    ("Head", L::Head),
    ("LeftUpperArm", L::LeftShoulder),
    ("RightUpperArm", L::RightShoulder),
    ("LeftLowerArm", L::LeftElbow),
    ("RightLowerArm", L::RightElbow),
    ("LeftHand", L::LeftWrist),
    ("RightHand", L::RightWrist),
    ("LeftMiddleProximal", L::LeftHandTip),
    ("RightMiddleProximal", L::RightHandTip),
];

fn to_odori(u: Vec3) -> Vec3 {
    Vec3::new(u.z, -u.x, u.y)
}

fn to_unity(o: Vec3) -> Vec3 {
    Vec3::new(-o.y, o.z, o.x)
}

/// Collects one frame's messages (a bundle, or single messages up to `/VMC/Ext/OK`).
#[derive(Debug, Default)]
pub struct Assembler {
    bones: BTreeMap<String, (Vec3, Quat)>,
    time: Option<f64>,
    frames: u64,
}

impl Assembler {
    pub fn datagram(&mut self, bytes: &[u8]) -> Result<Option<LiveFrame>, String> {
        let (_, packet) = rosc::decoder::decode_udp(bytes).map_err(|e| format!("not OSC: {e}"))?;
        let mut done = false;
        let mut bones_seen = false;
        self.packet(&packet, &mut done, &mut bones_seen)?;
        // A bundle of bones is a frame even without `/VMC/Ext/OK`.
        if done || (bones_seen && matches!(packet, OscPacket::Bundle(_))) {
            return Ok(self.finish());
        }
        Ok(None)
    }

    fn packet(&mut self, p: &OscPacket, done: &mut bool, bones: &mut bool) -> Result<(), String> {
        match p {
            OscPacket::Bundle(b) => {
                for c in &b.content {
                    self.packet(c, done, bones)?;
                }
            }
            OscPacket::Message(m) => self.message(m, done, bones)?,
        }
        Ok(())
    }

    fn message(&mut self, m: &OscMessage, done: &mut bool, bones: &mut bool) -> Result<(), String> {
        match m.addr.as_str() {
            "/VMC/Ext/Root/Pos" | "/VMC/Ext/Bone/Pos" => {
                let name = match m.args.first() {
                    Some(OscType::String(s)) => s.clone(),
                    _ => return Err(format!("{} without a bone name", m.addr)),
                };
                let f: Vec<f32> = m.args[1..]
                    .iter()
                    .filter_map(|a| match a {
                        OscType::Float(v) => Some(*v),
                        OscType::Double(v) => Some(*v as f32),
                        _ => None,
                    })
                    .collect();
                if f.len() < 7 || f.iter().any(|v| !v.is_finite()) {
                    return Err(format!("{} {name}: needs 7 finite floats", m.addr));
                }
                let name = if m.addr == "/VMC/Ext/Root/Pos" {
                    "Root".to_string()
                } else {
                    name
                };
                let q = Quat::from_xyzw(f[3], f[4], f[5], f[6]).normalize();
                self.bones.insert(name, (Vec3::new(f[0], f[1], f[2]), q));
                *bones = true;
            }
            "/VMC/Ext/T" => {
                if let Some(OscType::Float(t)) = m.args.first() {
                    self.time = Some(*t as f64);
                }
            }
            "/VMC/Ext/OK" => *done = true,
            _ => {}
        }
        Ok(())
    }

    fn finish(&mut self) -> Option<LiveFrame> {
        if self.bones.is_empty() {
            return None;
        }
        let mut world: BTreeMap<&str, (Vec3, Quat)> = BTreeMap::new();
        let root = self
            .bones
            .get("Root")
            .copied()
            .unwrap_or((Vec3::ZERO, Quat::IDENTITY));
        world.insert("Root", root);
        for (bone, parent) in BONES {
            // A missing intermediate bone (no UpperChest) chains to the nearest present.
            let mut p = parent;
            while !world.contains_key(p) {
                p = BONES
                    .iter()
                    .find(|(b, _)| *b == p)
                    .map_or("Root", |(_, pp)| pp);
            }
            if let Some((lp, lq)) = self.bones.get(bone) {
                let (pp, pq) = world[p];
                world.insert(bone, (pp + pq * *lp, pq * *lq));
            }
        }
        let mut landmarks = Landmarks::new();
        for (bone, lm) in LANDMARKS {
            if let Some((p, _)) = world.get(bone) {
                landmarks.insert(lm, to_odori(*p));
            }
        }
        self.bones.clear();
        self.frames += 1;
        Some(LiveFrame {
            seq: None,
            stream_time_s: self.time.take(),
            landmarks,
        })
    }
}

/// Encodes one frame as one OSC bundle: the root at the origin, each bone's position local
/// to its parent (identity rotations, so local offsets are world differences), the time and
/// `/VMC/Ext/OK`.
pub fn encode(time_s: f64, lm: &Landmarks) -> Vec<u8> {
    let by_bone: BTreeMap<&str, Vec3> = LANDMARKS
        .iter()
        .filter_map(|(b, l)| lm.get(l).map(|p| (*b, to_unity(*p))))
        .collect();
    let mut world: BTreeMap<&str, Vec3> = BTreeMap::new();
    world.insert("Root", Vec3::ZERO);
    if let (Some(l), Some(r)) = (lm.get(&L::LeftHip), lm.get(&L::RightHip)) {
        world.insert("Hips", to_unity(0.5 * (*l + *r)));
    }
    let chest = match (lm.get(&L::Spine), lm.get(&L::Neck)) {
        (Some(s), Some(n)) => Some(to_unity(s.lerp(*n, 0.5))),
        _ => None,
    };
    let msg = |addr: &str, name: &str, p: Vec3| {
        let mut args = vec![OscType::String(name.to_string())];
        args.extend([p.x, p.y, p.z, 0.0, 0.0, 0.0, 1.0].map(OscType::Float));
        OscPacket::Message(OscMessage {
            addr: addr.to_string(),
            args,
        })
    };
    let mut content = vec![msg("/VMC/Ext/Root/Pos", "root", Vec3::ZERO)];
    for (bone, parent) in BONES {
        let p = match bone {
            "Hips" => world.get("Hips").copied(),
            "Chest" => chest,
            "UpperChest" => None,
            _ => by_bone.get(bone).copied(),
        };
        let Some(p) = p else { continue };
        let mut anchor = parent;
        while !world.contains_key(anchor) {
            anchor = BONES
                .iter()
                .find(|(b, _)| *b == anchor)
                .map_or("Root", |(_, pp)| pp);
        }
        let local = p - world[anchor];
        world.insert(bone, p);
        content.push(msg("/VMC/Ext/Bone/Pos", bone, local));
    }
    content.push(OscPacket::Message(OscMessage {
        addr: "/VMC/Ext/T".into(),
        args: vec![OscType::Float(time_s as f32)],
    }));
    content.push(OscPacket::Message(OscMessage {
        addr: "/VMC/Ext/OK".into(),
        args: vec![OscType::Int(1)],
    }));
    let bundle = OscPacket::Bundle(rosc::OscBundle {
        timetag: rosc::OscTime {
            seconds: 0,
            fractional: 1,
        },
        content,
    });
    rosc::encoder::encode(&bundle).unwrap_or_default()
}
