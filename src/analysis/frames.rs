//! SPEC §2.1–2: body-centred frames. Origin between the waist points, e_z vertical, e_y
//! along the horizontal waist line for the left limbs and its negation for the right; e_x
//! forward for both. The right frame is the mirror image of the left, so a right-limb
//! movement and the mirrored left-limb movement have the same coordinates — which is what
//! lets mirror-symmetric movements share a label.

use glam::DVec3;

/// The four end effectors, in this order everywhere. One name each (`left_hand`…) for the
/// JSON, the command line and messages, derived once from the variant.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Effector {
    LeftHand,
    RightHand,
    LeftFoot,
    RightFoot,
}

pub const EFFECTORS: [Effector; 4] = [
    Effector::LeftHand,
    Effector::RightHand,
    Effector::LeftFoot,
    Effector::RightFoot,
];

impl Effector {
    pub fn name(self) -> &'static str {
        self.into()
    }

    pub fn is_left(self) -> bool {
        matches!(self, Effector::LeftHand | Effector::LeftFoot)
    }

    pub fn is_hand(self) -> bool {
        matches!(self, Effector::LeftHand | Effector::RightHand)
    }

    /// Its place in [`EFFECTORS`] (and in every per-effector array).
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for Effector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Effector {
    type Err = String;

    /// The JSON name (`left_hand`…); the error lists the four.
    fn from_str(s: &str) -> Result<Effector, String> {
        <Effector as clap::ValueEnum>::from_str(s, false).map_err(|_| {
            let names: Vec<&str> = EFFECTORS.iter().map(|e| e.name()).collect();
            format!("expected one of {}", names.join(", "))
        })
    }
}

/// World positions per frame of the two waist points and the four end effectors.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPoints {
    pub frame_rate: f64,
    pub left_waist: Vec<DVec3>,
    pub right_waist: Vec<DVec3>,
    /// Indexed like [`EFFECTORS`].
    pub effectors: [Vec<DVec3>; 4],
}

impl BodyPoints {
    pub fn len(&self) -> usize {
        self.left_waist.len()
    }

    pub fn is_empty(&self) -> bool {
        self.left_waist.is_empty()
    }

    /// Every point scaled by `s` about the origin: a performer's points at the humanoid's
    /// size (the retargeting scale), so lengths and thresholds mean the same on both.
    pub fn scaled(mut self, s: f64) -> BodyPoints {
        for v in [&mut self.left_waist, &mut self.right_waist]
            .into_iter()
            .chain(self.effectors.iter_mut())
        {
            v.iter_mut().for_each(|p| *p *= s);
        }
        self
    }
}

/// Each effector's trajectory in its limb's body-centred frame.
pub fn to_body_frames(p: &BodyPoints) -> [Vec<DVec3>; 4] {
    let n = p.len();
    let mut out: [Vec<DVec3>; 4] = Default::default();
    let mut last_y = DVec3::Y;
    for f in 0..n {
        let (l, r) = (p.left_waist[f], p.right_waist[f]);
        let o = 0.5 * (l + r);
        let ez = DVec3::Z;
        let across = (l - r).reject_from_normalized(ez);
        // Waist points on top of each other (never in a person): keep the last direction.
        let ey = if across.length() > 1e-6 {
            across.normalize()
        } else {
            last_y
        };
        last_y = ey;
        let ex = ey.cross(ez);
        for (k, e) in EFFECTORS.iter().enumerate() {
            let d = p.effectors[k][f] - o;
            let y = if e.is_left() { ey } else { -ey };
            out[k].push(DVec3::new(d.dot(ex), d.dot(y), d.dot(ez)));
        }
    }
    out
}

/// Waist and end-effector points of a humanoid motion: the hip joints and the palm
/// centres and soles of the model.
pub fn from_motion(
    model: &crate::humanoid::Model,
    motion: &crate::humanoid::Motion,
) -> Result<BodyPoints, crate::humanoid::HumanoidError> {
    let lw = model.link_index("left_hip_yaw")?;
    let rw = model.link_index("right_hip_yaw")?;
    let ee = |name: &str| model.end_effector(name).map(|e| (e.link, e.point));
    let pts = [
        ee("left_hand")?,
        ee("right_hand")?,
        ee("left_foot")?,
        ee("right_foot")?,
    ];
    let mut out = BodyPoints {
        frame_rate: motion.frame_rate as f64,
        left_waist: Vec::with_capacity(motion.len()),
        right_waist: Vec::with_capacity(motion.len()),
        effectors: Default::default(),
    };
    let d = |v: glam::Vec3| v.as_dvec3();
    for pose in &motion.frames {
        let t = model.fk(pose)?;
        out.left_waist.push(d(t.origin(lw)));
        out.right_waist.push(d(t.origin(rw)));
        for (k, (link, p)) in pts.iter().enumerate() {
            out.effectors[k].push(d(t.point(*link, *p)));
        }
    }
    Ok(out)
}

/// Waist and end-effector points of the capture itself (the performer's hip joints,
/// wrists and ankles, at the performer's own size): SPEC §2.1 allows analysing these
/// instead of the retargeted humanoid's. A landmark missing in a frame keeps its last
/// position (its first, before it appears); `None` without both hips.
pub fn from_track(track: &crate::mocap::mapping::LandmarkTrack) -> Option<BodyPoints> {
    use crate::mocap::mapping::Landmark as L;
    let series = |lm: L| -> Option<Vec<DVec3>> {
        let first = track.frames.iter().find_map(|f| f.get(&lm))?.as_dvec3();
        let mut last = first;
        Some(
            track
                .frames
                .iter()
                .map(|f| {
                    if let Some(p) = f.get(&lm) {
                        last = p.as_dvec3();
                    }
                    last
                })
                .collect(),
        )
    };
    let or_zero = |lm: L| series(lm).unwrap_or_else(|| vec![DVec3::ZERO; track.frames.len()]);
    Some(BodyPoints {
        frame_rate: track.frame_rate,
        left_waist: series(L::LeftHip)?,
        right_waist: series(L::RightHip)?,
        // The retargeting's own effector landmarks, in the same order as [`EFFECTORS`].
        effectors: crate::humanoid::retarget::EFFECTORS.map(|(_, lm)| or_zero(lm)),
    })
}
