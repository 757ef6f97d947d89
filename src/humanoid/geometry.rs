//! Triangle meshes for the humanoid's links, generated from the design table's shapes.
//! They exist so the glTF file carries real geometry that any viewer shows; odori's own
//! renderer draws the same meshes read back from that file. Deterministic by construction
//! (no randomness, fixed tessellation) so the generated file is byte-for-byte reproducible.

use super::design::Shape;
use glam::{Quat, Vec3};
use std::f32::consts::{PI, TAU};

/// An indexed triangle mesh with per-vertex normals, counter-clockwise front faces.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u16>,
}

impl TriMesh {
    fn push(&mut self, p: Vec3, n: Vec3) -> u16 {
        self.positions.push(p.to_array());
        self.normals.push(n.normalize_or_zero().to_array());
        (self.positions.len() - 1) as u16
    }

    /// Appends another mesh, offsetting its indices.
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.positions.len() as u16;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Axis-aligned bounds of the positions, `(min, max)`.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

/// A UV sphere of unit radius, scaled to an ellipsoid with semi-axes `radii` at `c`.
pub fn ellipsoid(c: Vec3, radii: Vec3, rings: u32, segments: u32) -> TriMesh {
    let mut m = TriMesh::default();
    for i in 0..=rings {
        let v = i as f32 / rings as f32;
        // From the bottom pole up, so that (a, a+1, b) winds counter-clockwise outside.
        let theta = PI - v * PI;
        for j in 0..=segments {
            let u = j as f32 / segments as f32;
            let phi = u * TAU;
            let unit = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            // The normal of a scaled sphere is the unit normal divided by the scale.
            m.push(c + unit * radii, unit / radii);
        }
    }
    grid_indices(&mut m, rings, segments, 0);
    m
}

/// A capsule of radius `r` around the segment from `a` to `b`.
pub fn capsule(a: Vec3, b: Vec3, r: f32, rings_half: u32, segments: u32) -> TriMesh {
    let axis = b - a;
    let len = axis.length();
    let rot = Quat::from_rotation_arc(Vec3::Z, axis.normalize_or(Vec3::Z));
    let mut m = TriMesh::default();
    // Rings from the bottom pole (at a) to the top pole (at b), in a frame where the
    // capsule runs along +z from 0 to len.
    let rings = 2 * rings_half + 1;
    for i in 0..=rings {
        let (theta, z0) = if i <= rings_half {
            (PI - (i as f32 / rings_half as f32) * (PI / 2.0), 0.0)
        } else {
            let k = i - rings_half - 1;
            (
                (PI / 2.0) - (k as f32 / rings_half as f32) * (PI / 2.0),
                len,
            )
        };
        for j in 0..=segments {
            let phi = j as f32 / segments as f32 * TAU;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let p = Vec3::new(0.0, 0.0, z0) + n * r;
            m.push(a + rot * p, rot * n);
        }
    }
    grid_indices(&mut m, rings, segments, 0);
    m
}

/// A box centred at `c` with half-extents `half`, flat-shaded.
pub fn cuboid(c: Vec3, half: Vec3) -> TriMesh {
    let mut m = TriMesh::default();
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    for (n, u, v) in faces {
        let base = m.positions.len() as u16;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = n + u * su + v * sv;
            m.push(c + p * half, n);
        }
        m.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

fn grid_indices(m: &mut TriMesh, rings: u32, segments: u32, base: u32) {
    let w = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let a = (base + i * w + j) as u16;
            let b = (base + (i + 1) * w + j) as u16;
            // Counter-clockwise seen from outside.
            m.indices.extend_from_slice(&[a, a + 1, b, a + 1, b + 1, b]);
        }
    }
}

/// The mesh of one link shape, or `None` for a link without geometry.
pub fn shape_mesh(shape: &Shape) -> Option<TriMesh> {
    match *shape {
        Shape::None => None,
        Shape::Capsule { end, r } => Some(capsule(Vec3::ZERO, end, r, 6, 20)),
        Shape::Ellipsoid { c, radii } => Some(ellipsoid(c, radii, 14, 24)),
        Shape::Box { c, half } => Some(cuboid(c, half)),
        Shape::Head { c, r } => {
            let mut m = ellipsoid(c, Vec3::new(r * 0.95, r * 0.85, r), 16, 24);
            m.append(&capsule(
                Vec3::new(0.0, 0.0, -0.02),
                Vec3::new(0.0, 0.0, c.z - 0.6 * r),
                0.05,
                4,
                16,
            ));
            // The nose: facing direction must be unmistakable (a mirrored performer).
            m.append(&ellipsoid(
                c + Vec3::new(0.9 * r, 0.0, -0.1 * r),
                Vec3::new(0.03, 0.018, 0.025),
                8,
                12,
            ));
            Some(m)
        }
    }
}

/// Diagonal inertia (about the centre of mass, link axes) of a solid of `mass` with this
/// shape, for the multi-body ZMP. Links without a shape are treated as point masses.
pub fn shape_inertia(shape: &Shape, mass: f32) -> [f32; 3] {
    match *shape {
        Shape::None => [0.0; 3],
        Shape::Capsule { end, r } => {
            // Approximated as a solid cylinder along the capsule axis.
            let l = end.length();
            let across = mass * (3.0 * r * r + l * l) / 12.0;
            let along = mass * r * r / 2.0;
            let d = end.normalize_or(Vec3::Z).abs();
            // Axis-aligned segments only in the design: pick by dominant component.
            let mut i = [across; 3];
            let k = if d.x > d.y && d.x > d.z {
                0
            } else if d.y > d.z {
                1
            } else {
                2
            };
            i[k] = along;
            i
        }
        Shape::Ellipsoid { radii: s, .. } => [
            mass * (s.y * s.y + s.z * s.z) / 5.0,
            mass * (s.x * s.x + s.z * s.z) / 5.0,
            mass * (s.x * s.x + s.y * s.y) / 5.0,
        ],
        Shape::Box { half: h, .. } => [
            mass * (h.y * h.y + h.z * h.z) / 3.0,
            mass * (h.x * h.x + h.z * h.z) / 3.0,
            mass * (h.x * h.x + h.y * h.y) / 3.0,
        ],
        Shape::Head { r, .. } => [0.4 * mass * r * r; 3],
    }
}
