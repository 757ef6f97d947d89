//! The humanoid as a Choreonoid body file (`.body`, YAML, format 2.0), so a `.seq` that
//! odori exports loads in Choreonoid with the robot it was made for: the same link tree,
//! joint names, joint ids (the `.seq` column order), axes, limits, masses, centres of mass
//! and inertias as the glTF in `models/`, and the same shapes (Choreonoid has no ellipsoid,
//! so an ellipsoid is a unit sphere scaled; its capsules and cylinders run along y, so they
//! are turned onto the link's segment). `foot_links` names the soles for Choreonoid's
//! balancer.

use super::design::{self, shape_of, Shape};
use super::Model;
use glam::{Quat, Vec3};
use std::fmt::Write;

/// The file name the body is written under, next to a `.seq` and in `models/`.
pub const BODY_NAME: &str = "humanoid31.body";

fn v3(v: Vec3) -> String {
    format!("[ {}, {}, {} ]", v.x, v.y, v.z)
}

/// The `elements:` lines of one link (indented by `pad`), empty for a link without a body.
fn elements(shape: Shape, colour: [f32; 4], pad: &str) -> String {
    let appearance = format!(
        "appearance: {{ material: {{ diffuse_color: [ {}, {}, {} ] }} }}",
        colour[0], colour[1], colour[2]
    );
    let transformed = |translation: Vec3,
                       rotation: Option<Quat>,
                       scale: Option<Vec3>,
                       geometry: String| {
        let mut s = format!(
            "{pad}elements:\n{pad}  -\n{pad}    type: Transform\n{pad}    translation: {}\n",
            v3(translation)
        );
        if let Some(q) = rotation {
            let (axis, angle) = q.to_axis_angle();
            let _ = writeln!(
                s,
                "{pad}    rotation: [ {}, {}, {}, {} ]",
                axis.x, axis.y, axis.z, angle
            );
        }
        if let Some(k) = scale {
            let _ = writeln!(s, "{pad}    scale: {}", v3(k));
        }
        let _ = write!(
            s,
            "{pad}    elements:\n{pad}      -\n{pad}        type: Shape\n{pad}        geometry: {geometry}\n{pad}        {appearance}\n"
        );
        s
    };
    match shape {
        Shape::None => String::new(),
        Shape::Capsule { end, r } => {
            let turn = Quat::from_rotation_arc(Vec3::Y, end.normalize_or(Vec3::Y));
            transformed(
                end * 0.5,
                Some(turn),
                None,
                format!("{{ type: Capsule, radius: {r}, height: {} }}", end.length()),
            )
        }
        Shape::Ellipsoid { c, radii } => {
            transformed(c, None, Some(radii), "{ type: Sphere, radius: 1 }".into())
        }
        Shape::Box { c, half } => transformed(
            c,
            None,
            None,
            format!("{{ type: Box, size: {} }}", v3(half * 2.0)),
        ),
        Shape::Head { c, r } => transformed(
            c,
            None,
            Some(Vec3::new(0.95, 0.85, 1.0)),
            format!("{{ type: Sphere, radius: {r} }}"),
        ),
    }
}

/// The `.body` text of the model.
pub fn to_body(model: &Model) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# odori humanoid, 31 joints (SPEC §4), written from {} by `odori model`.\n\
         format: ChoreonoidBody\nformat_version: 2.0\nangle_unit: radian\nname: odori_humanoid31\nroot_link: {}\nlinks:",
        model.source.display(),
        model.links[0].name
    );
    for link in &model.links {
        let _ = writeln!(s, "  -\n    name: {}", link.name);
        if let Some(p) = link.parent {
            let _ = writeln!(s, "    parent: {}", model.links[p].name);
        }
        let _ = writeln!(s, "    translation: {}", v3(link.offset));
        match link.joint.map(|j| &model.joints[j]) {
            Some(j) => {
                let _ = writeln!(
                    s,
                    "    joint_type: revolute\n    joint_id: {}\n    joint_axis: {}\n    joint_range: [ {}, {} ]",
                    j.index,
                    v3(j.axis),
                    j.lower,
                    j.upper
                );
            }
            None => {
                let _ = writeln!(s, "    joint_type: free");
            }
        }
        let i = link.inertia;
        let _ = writeln!(
            s,
            "    mass: {}\n    center_of_mass: {}\n    inertia: [ {}, 0, 0, 0, {}, 0, 0, 0, {} ]",
            link.mass,
            v3(link.com),
            i.x,
            i.y,
            i.z
        );
        let colour = link
            .mesh
            .and_then(|m| model.meshes.get(m))
            .map_or([0.7, 0.7, 0.7, 1.0], |m| m.colour);
        s.push_str(&elements(shape_of(&link.name), colour, "    "));
    }
    let _ = writeln!(s, "foot_links:");
    for (name, _, point) in design::END_EFFECTORS.iter().skip(2) {
        let link = if name.starts_with("left") {
            "left_ankle_roll"
        } else {
            "right_ankle_roll"
        };
        let _ = writeln!(s, "  - link: {link}\n    sole_center: {}", v3(*point));
    }
    s
}
