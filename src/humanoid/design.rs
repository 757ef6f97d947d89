//! The humanoid's design table: the one place where the 31 joints, their axes, limits and
//! the link proportions and masses are written down. The glTF file in `models/` is generated
//! from this table (see [`super::gltf_gen`]) and the program reads the glTF back, so other
//! tools and odori see the same body. Nothing here may depend on a file or a GPU.
//!
//! Frame convention (REP-103, as the SPEC's `e_z = (0,0,1)`): x forward, y to the
//! humanoid's left, z up; metres, radians. In the rest pose (all angles 0) the humanoid
//! stands upright facing +x with its arms hanging at its sides.
//!
//! Sign conventions follow HRP-2: every pitch joint turns about +y, every roll joint about
//! +x, every yaw joint about +z, on both sides, so the *limits* of roll and yaw joints are
//! mirrored between left and right while the axes are not. Knee flexion is positive, elbow
//! flexion negative, hip and shoulder flexion (limb forward) negative.
//!
//! The limits are those of a trained dancer, not of an average adult or of a robot: hip
//! external rotation (turn-out) to 69°, abduction to 80° and adduction to 52° (crossed
//! positions such as a turned-out passé), flexion to 137°, pointed feet to
//! 74° of plantar flexion, knees and elbows that hyperextend by 6° (common, and seen in
//! every capture at heel strike). A robot's tighter limits are the balance filter's business.

use glam::Vec3;

/// Total height of the humanoid, floor to the top of the head, in metres.
pub const HEIGHT: f32 = 1.65;
/// Total mass in kilograms (an adult of 1.65 m).
pub const TOTAL_MASS: f32 = 58.0;

/// Which geometric primitive represents a link's body in the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// No geometry (an intermediate link of a multi-axis joint).
    None,
    /// A capsule of radius `r` from the link origin to `end` (link frame).
    Capsule { end: Vec3, r: f32 },
    /// An ellipsoid centred at `c` with semi-axes `radii`.
    Ellipsoid { c: Vec3, radii: Vec3 },
    /// An axis-aligned box centred at `c` with half-extents `half`.
    Box { c: Vec3, half: Vec3 },
    /// The head: a sphere at `c` of radius `r`, with a nose that shows where it faces.
    Head { c: Vec3, r: f32 },
}

/// Material class of a link: left and right limbs must be told apart at a glance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
    Centre,
    Head,
}

/// One row of the design table: a joint and the link it moves.
#[derive(Debug, Clone, Copy)]
pub struct LinkDesign {
    /// Joint name (also the glTF node name of the link it moves).
    pub name: &'static str,
    /// Parent link name (`"waist"` for the first joint of each chain).
    pub parent: &'static str,
    /// Position of this joint in the parent link's frame, at rest.
    pub offset: Vec3,
    /// Unit rotation axis in the parent's (rest) frame.
    pub axis: Vec3,
    /// Lower limit in radians.
    pub lower: f32,
    /// Upper limit in radians.
    pub upper: f32,
    /// Mass of the link in kilograms.
    pub mass: f32,
    /// Centre of mass in the link frame.
    pub com: Vec3,
    pub shape: Shape,
    pub side: Side,
}

const X: Vec3 = Vec3::X;
const Y: Vec3 = Vec3::Y;
const Z: Vec3 = Vec3::Z;
const O: Vec3 = Vec3::ZERO;

/// Name of the free-floating root link (6-DOF root pose).
pub const ROOT: &str = "waist";
/// Height of the waist origin above the floor in the rest pose.
pub const WAIST_HEIGHT: f32 = 0.93;
/// Mass of the waist (pelvis) link.
pub const WAIST_MASS: f32 = 0.1117 * TOTAL_MASS;
/// The waist link's shape.
pub const WAIST_SHAPE: Shape = Shape::Ellipsoid {
    c: Vec3::new(0.0, 0.0, 0.0),
    radii: Vec3::new(0.10, 0.15, 0.09),
};

// Segment lengths (Drillis & Contini fractions of the height).
const HIP_Y: f32 = 0.085; // half the distance between hip joint centres
const HIP_DROP: f32 = 0.06; // hip joints below the waist origin
const THIGH: f32 = 0.40;
const SHANK: f32 = 0.405;
const ANKLE_H: f32 = WAIST_HEIGHT - HIP_DROP - THIGH - SHANK; // ankle above the sole
const CHEST_UP: f32 = 0.10; // lumbar joint above the waist origin
const SHOULDER_UP: f32 = 0.33; // shoulder joints above the lumbar joint
const SHOULDER_Y: f32 = 0.19;
const NECK_UP: f32 = 0.38; // neck joint above the lumbar joint
const UPPER_ARM: f32 = 0.305;
const FOREARM: f32 = 0.245;

// Segment masses (de Leva fractions of the total mass).
const M: f32 = TOTAL_MASS;

macro_rules! leg {
    ($s:literal, $side:expr, $sgn:expr) => {
        [
            LinkDesign {
                name: concat!($s, "_hip_yaw"),
                parent: ROOT,
                offset: Vec3::new(0.0, $sgn * HIP_Y, -HIP_DROP),
                axis: Z,
                lower: if $sgn > 0.0 { -0.7 } else { -1.2 },
                upper: if $sgn > 0.0 { 1.2 } else { 0.7 },
                mass: 0.004 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_hip_roll"),
                parent: concat!($s, "_hip_yaw"),
                offset: O,
                axis: X,
                lower: if $sgn > 0.0 { -0.9 } else { -1.4 },
                upper: if $sgn > 0.0 { 1.4 } else { 0.9 },
                mass: 0.004 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_hip_pitch"),
                parent: concat!($s, "_hip_roll"),
                offset: O,
                axis: Y,
                lower: -2.4,
                upper: 0.6,
                mass: 0.1416 * M - 0.008 * M,
                com: Vec3::new(0.0, 0.0, -0.41 * THIGH),
                shape: Shape::Capsule {
                    end: Vec3::new(0.0, 0.0, -THIGH),
                    r: 0.065,
                },
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_knee_pitch"),
                parent: concat!($s, "_hip_pitch"),
                offset: Vec3::new(0.0, 0.0, -THIGH),
                axis: Y,
                lower: -0.1,
                upper: 2.6,
                mass: 0.0433 * M,
                com: Vec3::new(0.0, 0.0, -0.44 * SHANK),
                shape: Shape::Capsule {
                    end: Vec3::new(0.0, 0.0, -SHANK),
                    r: 0.048,
                },
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_ankle_pitch"),
                parent: concat!($s, "_knee_pitch"),
                offset: Vec3::new(0.0, 0.0, -SHANK),
                axis: Y,
                lower: -0.7,
                upper: 1.3,
                mass: 0.002 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_ankle_roll"),
                parent: concat!($s, "_ankle_pitch"),
                offset: O,
                axis: X,
                lower: -0.5,
                upper: 0.5,
                mass: 0.0137 * M - 0.002 * M,
                com: Vec3::new(0.06, 0.0, -0.5 * ANKLE_H),
                shape: Shape::Box {
                    c: Vec3::new(0.075, 0.0, -0.5 * ANKLE_H),
                    half: Vec3::new(0.125, 0.045, 0.5 * ANKLE_H),
                },
                side: $side,
            },
        ]
    };
}

macro_rules! arm {
    ($s:literal, $side:expr, $sgn:expr) => {
        [
            LinkDesign {
                name: concat!($s, "_shoulder_pitch"),
                parent: "chest_roll",
                offset: Vec3::new(0.0, $sgn * SHOULDER_Y, SHOULDER_UP),
                axis: Y,
                lower: -3.1,
                upper: 1.0,
                mass: 0.002 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_shoulder_roll"),
                parent: concat!($s, "_shoulder_pitch"),
                offset: O,
                axis: X,
                lower: if $sgn > 0.0 { -0.4 } else { -3.1 },
                upper: if $sgn > 0.0 { 3.1 } else { 0.4 },
                mass: 0.002 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_shoulder_yaw"),
                parent: concat!($s, "_shoulder_roll"),
                offset: O,
                axis: Z,
                lower: -2.4,
                upper: 2.4,
                mass: 0.0271 * M - 0.004 * M,
                com: Vec3::new(0.0, 0.0, -0.42 * UPPER_ARM),
                shape: Shape::Capsule {
                    end: Vec3::new(0.0, 0.0, -UPPER_ARM),
                    r: 0.045,
                },
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_elbow_pitch"),
                parent: concat!($s, "_shoulder_yaw"),
                offset: Vec3::new(0.0, 0.0, -UPPER_ARM),
                axis: Y,
                lower: -2.6,
                upper: 0.1,
                mass: 0.0162 * M,
                com: Vec3::new(0.0, 0.0, -0.43 * FOREARM),
                shape: Shape::Capsule {
                    end: Vec3::new(0.0, 0.0, -FOREARM),
                    r: 0.036,
                },
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_wrist_yaw"),
                parent: concat!($s, "_elbow_pitch"),
                offset: Vec3::new(0.0, 0.0, -FOREARM),
                axis: Z,
                lower: -1.5,
                upper: 1.5,
                mass: 0.0005 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_wrist_pitch"),
                parent: concat!($s, "_wrist_yaw"),
                offset: O,
                axis: Y,
                lower: -1.2,
                upper: 1.2,
                mass: 0.0005 * M,
                com: O,
                shape: Shape::None,
                side: $side,
            },
            LinkDesign {
                name: concat!($s, "_wrist_roll"),
                parent: concat!($s, "_wrist_pitch"),
                offset: O,
                axis: X,
                lower: -0.6,
                upper: 0.6,
                mass: 0.0061 * M - 0.001 * M,
                com: Vec3::new(0.0, 0.0, -0.08),
                shape: Shape::Ellipsoid {
                    c: Vec3::new(0.0, 0.0, -0.08),
                    radii: Vec3::new(0.045, 0.022, 0.085),
                },
                side: $side,
            },
        ]
    };
}

const LEFT_LEG: [LinkDesign; 6] = leg!("left", Side::Left, 1.0);
// The side sign multiplies every lateral offset; for the right side that is −1 × …
#[allow(clippy::neg_multiply)]
const RIGHT_LEG: [LinkDesign; 6] = leg!("right", Side::Right, -1.0);
const LEFT_ARM: [LinkDesign; 7] = arm!("left", Side::Left, 1.0);
#[allow(clippy::neg_multiply)]
const RIGHT_ARM: [LinkDesign; 7] = arm!("right", Side::Right, -1.0);

const TORSO_NECK: [LinkDesign; 5] = [
    LinkDesign {
        name: "chest_yaw",
        parent: ROOT,
        offset: Vec3::new(0.0, 0.0, CHEST_UP),
        axis: Z,
        lower: -0.8,
        upper: 0.8,
        mass: 0.1633 * M,
        com: Vec3::new(0.0, 0.0, 0.06),
        shape: Shape::Ellipsoid {
            c: Vec3::new(0.0, 0.0, 0.06),
            radii: Vec3::new(0.095, 0.14, 0.11),
        },
        side: Side::Centre,
    },
    LinkDesign {
        name: "chest_pitch",
        parent: "chest_yaw",
        offset: O,
        axis: Y,
        lower: -0.5,
        upper: 1.2,
        mass: 0.003 * M,
        com: O,
        shape: Shape::None,
        side: Side::Centre,
    },
    LinkDesign {
        name: "chest_roll",
        parent: "chest_pitch",
        offset: O,
        axis: X,
        lower: -0.6,
        upper: 0.6,
        mass: 0.1566 * M,
        com: Vec3::new(0.0, 0.0, 0.23),
        shape: Shape::Ellipsoid {
            c: Vec3::new(0.0, 0.0, 0.235),
            radii: Vec3::new(0.11, 0.185, 0.17),
        },
        side: Side::Centre,
    },
    LinkDesign {
        name: "neck_yaw",
        parent: "chest_roll",
        offset: Vec3::new(0.0, 0.0, NECK_UP),
        axis: Z,
        lower: -1.3,
        upper: 1.3,
        mass: 0.004 * M,
        com: O,
        shape: Shape::None,
        side: Side::Centre,
    },
    LinkDesign {
        name: "neck_pitch",
        parent: "neck_yaw",
        offset: O,
        axis: Y,
        lower: -0.8,
        upper: 0.9,
        mass: 0.0694 * M - 0.004 * M,
        com: Vec3::new(0.0, 0.0, 0.12),
        shape: Shape::Head {
            c: Vec3::new(
                0.01,
                0.0,
                HEIGHT - WAIST_HEIGHT - CHEST_UP - NECK_UP - 0.105,
            ),
            r: 0.105,
        },
        side: Side::Head,
    },
];

/// The 31 joints in their canonical order (SPEC §4): left leg, right leg, torso, neck,
/// left arm, right arm. A joint's index in this list is its index in every angle vector.
pub fn links() -> Vec<LinkDesign> {
    let mut v = Vec::with_capacity(31);
    v.extend_from_slice(&LEFT_LEG);
    v.extend_from_slice(&RIGHT_LEG);
    v.extend_from_slice(&TORSO_NECK[..3]);
    v.extend_from_slice(&TORSO_NECK[3..]);
    v.extend_from_slice(&LEFT_ARM);
    v.extend_from_slice(&RIGHT_ARM);
    v
}

/// The shape of the link named `name` (the waist's included), `Shape::None` for a link
/// the table does not know.
pub fn shape_of(name: &str) -> Shape {
    if name == ROOT {
        return WAIST_SHAPE;
    }
    links()
        .iter()
        .find(|l| l.name == name)
        .map_or(Shape::None, |l| l.shape)
}

/// End effectors the analysis stage tracks, and the link each is attached to, with the
/// point in that link's frame (palm centre; sole under the ankle).
pub const END_EFFECTORS: [(&str, &str, Vec3); 4] = [
    ("left_hand", "left_wrist_roll", Vec3::new(0.0, 0.0, -0.08)),
    ("right_hand", "right_wrist_roll", Vec3::new(0.0, 0.0, -0.08)),
    (
        "left_foot",
        "left_ankle_roll",
        Vec3::new(0.0, 0.0, -ANKLE_H),
    ),
    (
        "right_foot",
        "right_ankle_roll",
        Vec3::new(0.0, 0.0, -ANKLE_H),
    ),
];
