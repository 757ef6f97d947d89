//! A motion as a Choreonoid body motion (`.seq`, "Standard Body Motion File Format",
//! format version 2): the root link's pose (`LinkPosition`, `XYZQWQXQYQZ`), the 31 joint
//! angles in joint-index order (`JointDisplacement`, radians) and, when given, the ZMP in
//! world coordinates. Written as plain YAML text with shortest round-trip numbers, so the
//! file reads back to the same values.

use super::Motion;
use std::fmt::Write;

/// The `.seq` text of a motion; `zmp` (one point per frame, metres) is optional.
pub fn to_seq(motion: &Motion, zmp: Option<&[[f64; 3]]>) -> String {
    let n = motion.len();
    let rate = motion.frame_rate;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# odori body motion: {}\ntype: CompositeSeq\ncontent: BodyMotion\nformatVersion: 2\nframeRate: {rate}\nnumFrames: {n}\ncomponents:",
        motion.name.replace('\n', " ")
    );
    let _ = writeln!(
        s,
        "  -\n    type: MultiSE3Seq\n    content: LinkPosition\n    numParts: 1\n    frameRate: {rate}\n    numFrames: {n}\n    SE3Format: XYZQWQXQYQZ\n    frames:"
    );
    for p in &motion.frames {
        let (t, q) = (p.root_position, p.root_orientation);
        let _ = writeln!(
            s,
            "      - [ [ {}, {}, {}, {}, {}, {}, {} ] ]",
            t.x, t.y, t.z, q.w, q.x, q.y, q.z
        );
    }
    let dof = motion.frames.first().map_or(0, |p| p.angles.len());
    let _ = writeln!(
        s,
        "  -\n    type: MultiValueSeq\n    content: JointDisplacement\n    numParts: {dof}\n    frameRate: {rate}\n    numFrames: {n}\n    frames:"
    );
    for p in &motion.frames {
        let row: Vec<String> = p.angles.iter().map(|a| a.to_string()).collect();
        let _ = writeln!(s, "      - [ {} ]", row.join(", "));
    }
    if let Some(zmp) = zmp {
        let _ = writeln!(
            s,
            "  -\n    type: Vector3Seq\n    content: ZMP\n    frameRate: {rate}\n    numFrames: {}\n    frames:",
            zmp.len()
        );
        for z in zmp {
            let _ = writeln!(s, "      - [ {}, {}, {} ]", z[0], z[1], z[2]);
        }
    }
    s
}
