//! Which feet touch the floor and the support polygon they span: a foot is in contact when
//! its sole is within `contact_height` of the floor and moving slower than `contact_speed`;
//! the polygon is the convex hull of the sole corners of the feet in contact.

use super::feet::{Feet, Side};
use crate::humanoid::{HumanoidError, LinkTransforms, Model};
use glam::{DVec2, Vec3};

/// Contact of the two feet in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contact {
    pub left: bool,
    pub right: bool,
}

impl Contact {
    /// Whether the foot of `side` touches.
    pub fn on(self, side: Side) -> bool {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }
}

/// A convex polygon on the floor, counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportPolygon {
    pub vertices: Vec<DVec2>,
}

/// The sole corners of a foot link in its own frame (the box under the ankle).
pub fn sole_corners(model: &Model, foot_link: usize) -> Vec<Vec3> {
    let mesh = model.links[foot_link].mesh.map(|m| &model.meshes[m].mesh);
    let Some(mesh) = mesh else {
        return vec![Vec3::ZERO];
    };
    let (lo, hi) = mesh.bounds();
    [
        (lo[0], lo[1]),
        (hi[0], lo[1]),
        (hi[0], hi[1]),
        (lo[0], hi[1]),
    ]
    .iter()
    .map(|&(x, y)| Vec3::new(x, y, lo[2]))
    .collect()
}

/// The feet's sole corners in the world for given link transforms: (left, right).
pub fn feet_corners(
    model: &Model,
    t: &LinkTransforms,
) -> Result<(Vec<Vec3>, Vec<Vec3>), HumanoidError> {
    let (l, r) = (
        model.link_index("left_ankle_roll")?,
        model.link_index("right_ankle_roll")?,
    );
    let world = |link: usize| {
        sole_corners(model, link)
            .into_iter()
            .map(|p| t.point(link, p))
            .collect()
    };
    Ok((world(l), world(r)))
}

impl SupportPolygon {
    /// The convex hull of points (Andrew's monotone chain).
    pub fn hull(points: &[DVec2]) -> SupportPolygon {
        let mut p: Vec<DVec2> = points.to_vec();
        p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        p.dedup_by(|a, b| (*a - *b).length() < 1e-12);
        if p.len() < 3 {
            return SupportPolygon { vertices: p };
        }
        let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
        let mut lower: Vec<DVec2> = Vec::new();
        for &q in &p {
            while lower.len() >= 2
                && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0
            {
                lower.pop();
            }
            lower.push(q);
        }
        let mut upper: Vec<DVec2> = Vec::new();
        for &q in p.iter().rev() {
            while upper.len() >= 2
                && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0
            {
                upper.pop();
            }
            upper.push(q);
        }
        lower.pop();
        upper.pop();
        lower.extend(upper);
        SupportPolygon { vertices: lower }
    }

    /// Signed distance from `p` to the polygon's boundary: negative inside, positive outside.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        let v = &self.vertices;
        match v.len() {
            0 => f64::INFINITY,
            1 => (p - v[0]).length(),
            _ => {
                let mut inside = v.len() >= 3;
                let mut best = f64::INFINITY;
                for i in 0..v.len() {
                    let (a, b) = (v[i], v[(i + 1) % v.len()]);
                    let ab = b - a;
                    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-18)).clamp(0.0, 1.0);
                    best = best.min((p - (a + ab * t)).length());
                    if ab.perp_dot(p - a) < 0.0 {
                        inside = false;
                    }
                }
                if inside {
                    -best
                } else {
                    best
                }
            }
        }
    }
}

/// Contacts per frame: a foot touches when its lowest sole corner is within
/// `contact_height` of the floor and its sole centre moves slower than `contact_speed` (m/s).
pub fn contacts(
    model: &Model,
    motion: &crate::humanoid::Motion,
    contact_height: f32,
    contact_speed: f32,
) -> Result<Vec<Contact>, HumanoidError> {
    let mut corners = Vec::with_capacity(motion.len());
    for pose in &motion.frames {
        corners.push(feet_corners(model, &model.fk(pose)?)?);
    }
    let n = corners.len();
    let rate = motion.frame_rate;
    let centre = |c: &[Vec3]| c.iter().copied().sum::<Vec3>() / c.len() as f32;
    let touching = |f: usize, left: bool| {
        let c = if left { &corners[f].0 } else { &corners[f].1 };
        let low = c.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let (pa, pb) = if left {
            (&corners[a].0, &corners[b].0)
        } else {
            (&corners[a].1, &corners[b].1)
        };
        let speed = if a == b {
            0.0
        } else {
            (centre(pb) - centre(pa)).length() * rate / (b - a) as f32
        };
        low < contact_height && speed < contact_speed
    };
    Ok((0..n)
        .map(|f| Contact {
            left: touching(f, true),
            right: touching(f, false),
        })
        .collect())
}

/// The support polygon of a frame: the hull of the sole corners of the feet in contact.
pub fn support_polygon(contact: Contact, left: &[Vec3], right: &[Vec3]) -> SupportPolygon {
    soles_polygon(contact, left, right, f32::INFINITY)
}

/// The hull of the sole corners of the feet in contact that are no higher than `within`
/// above their own foot's lowest corner.
pub fn soles_polygon(
    contact: Contact,
    left: &[Vec3],
    right: &[Vec3],
    within: f32,
) -> SupportPolygon {
    let mut pts = Vec::new();
    for (on, corners) in [(contact.left, left), (contact.right, right)] {
        if !on {
            continue;
        }
        let low = corners.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
        pts.extend(
            corners
                .iter()
                .filter(|p| p.z <= low + within)
                .map(|p| DVec2::new(p.x as f64, p.y as f64)),
        );
    }
    SupportPolygon::hull(&pts)
}

impl SupportPolygon {
    /// The polygon with every edge moved inward by `margin` (convex polygons of three or
    /// more vertices; `None` when the margin swallows it).
    pub fn shrink(&self, margin: f64) -> Option<SupportPolygon> {
        let v = &self.vertices;
        if v.len() < 3 {
            return None;
        }
        let n = v.len();
        // Each edge as a line n·p = d with the inward normal n.
        let lines: Vec<(DVec2, f64)> = (0..n)
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % n]);
                let normal = (b - a).perp().normalize_or_zero();
                (normal, normal.dot(a) + margin)
            })
            .collect();
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let (n1, d1) = lines[(i + n - 1) % n];
            let (n2, d2) = lines[i];
            let det = n1.perp_dot(n2);
            if det.abs() < 1e-12 {
                continue;
            }
            out.push(DVec2::new(
                (d1 * n2.y - d2 * n1.y) / det,
                (n1.x * d2 - n2.x * d1) / det,
            ));
        }
        let shrunk = SupportPolygon::hull(&out);
        // A margin wider than the polygon flips it inside out: every vertex must lie inside.
        let ok = shrunk.vertices.len() >= 3
            && shrunk
                .vertices
                .iter()
                .all(|&p| self.signed_distance(p) <= -margin + 1e-9);
        ok.then_some(shrunk)
    }

    /// The point of the polygon (boundary included) nearest to `p`.
    pub fn closest_point(&self, p: DVec2) -> DVec2 {
        let v = &self.vertices;
        if v.is_empty() {
            return p;
        }
        if self.signed_distance(p) <= 0.0 {
            return p;
        }
        let mut best = v[0];
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-18)).clamp(0.0, 1.0);
            let q = a + ab * t;
            if (p - q).length() < (p - best).length() {
                best = q;
            }
        }
        best
    }
}

/// Contacts as the balance filter judges them: runs of touching or not touching shorter
/// than `min_s` seconds are flips of the detector (a foot brushing the floor, a heel
/// bouncing), so they take their neighbours' state; and where one foot lifts within `min_s`
/// of the other landing, with no frame of both, both count as touching in between — the
/// weight transfer a capture at 100–120 frames/s resolves badly.
pub fn steady_contacts(raw: &[Contact], rate: f32, min_s: f32) -> Vec<Contact> {
    let min = ((min_s * rate).round() as usize).max(1);
    let mut out = raw.to_vec();
    for side in 0..2 {
        let get = |c: &Contact| if side == 0 { c.left } else { c.right };
        let mut v: Vec<bool> = out.iter().map(get).collect();
        // Short runs inside the motion take the state around them.
        let mut i = 0;
        while i < v.len() {
            let mut j = i;
            while j < v.len() && v[j] == v[i] {
                j += 1;
            }
            if j - i < min && i > 0 && j < v.len() {
                let fill = !v[i];
                v[i..j].iter_mut().for_each(|x| *x = fill);
            }
            i = j;
        }
        for (c, x) in out.iter_mut().zip(v) {
            if side == 0 {
                c.left = x;
            } else {
                c.right = x;
            }
        }
    }
    // Bridge support switches that have no double support.
    let n = out.len();
    let mut bridged = out.clone();
    for f in 1..n {
        for (lifted, landed) in [(true, false), (false, true)] {
            // `lifted` side (true = left) stops touching at f…
            let was = |c: &Contact| if lifted { c.left } else { c.right };
            let other = |c: &Contact| if landed { c.left } else { c.right };
            if was(&out[f - 1]) && !was(&out[f]) && !other(&out[f - 1]) {
                // …and the other lands within `min` frames.
                if let Some(k) = (f..n.min(f + min)).find(|&k| other(&out[k])) {
                    for c in &mut bridged[f.saturating_sub(1)..=k] {
                        c.left = true;
                        c.right = true;
                    }
                }
            }
        }
    }
    bridged
}

/// Per frame: the support polygon of the feet `contacts` says touch, with the feet where
/// `targets` (left, right foot poses) puts them.
pub fn target_polygons(
    feet: &Feet,
    targets: &[[glam::Affine3A; 2]],
    contacts: &[Contact],
) -> Vec<Option<SupportPolygon>> {
    targets
        .iter()
        .zip(contacts)
        .map(|(t, &c)| {
            if !c.left && !c.right {
                return None;
            }
            let corners = |i: usize| -> Vec<Vec3> {
                feet.corners[i]
                    .iter()
                    .map(|&p| t[i].transform_point3(p))
                    .collect()
            };
            Some(support_polygon(c, &corners(0), &corners(1)))
        })
        .collect()
}
