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
    contacts_with(model, motion, contact_height, contact_speed, false)
}

/// As [`contacts`]; with `rolling`, a foot also touches where its lowest corner is slower
/// than `contact_speed` while its centre is not (see [`Touch::foot_touches`]).
pub fn contacts_with(
    model: &Model,
    motion: &crate::humanoid::Motion,
    contact_height: f32,
    contact_speed: f32,
    rolling: bool,
) -> Result<Vec<Contact>, HumanoidError> {
    let mut corners = Vec::with_capacity(motion.len());
    for pose in &motion.frames {
        corners.push(feet_corners(model, &model.fk(pose)?)?);
    }
    let n = corners.len();
    let judge = Touch {
        height: contact_height,
        speed: contact_speed,
        rate: motion.frame_rate,
        rolling,
    };
    let touching = |f: usize, left: bool| {
        let foot = |k: usize| {
            if left {
                corners[k].0.as_slice()
            } else {
                corners[k].1.as_slice()
            }
        };
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        judge.foot_touches(foot(a), foot(f), foot(b), b - a)
    };
    Ok((0..n)
        .map(|f| Contact {
            left: touching(f, true),
            right: touching(f, false),
        })
        .collect())
}

/// How a foot is judged on the floor (see [`Touch::foot_touches`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Metres above the floor the lowest sole corner may be.
    pub height: f32,
    /// m/s the foot must be slower than.
    pub speed: f32,
    /// Frames per second.
    pub rate: f32,
    /// A foot rolling over a corner touches too.
    pub rolling: bool,
}

impl Touch {
    /// Whether a foot with sole corners `now` touches, given its corners `frames` frames
    /// apart around it (`before`, `after`; zero apart: a one-frame motion, at rest). Its
    /// lowest corner must be within `height` of the floor and its sole centre slower than
    /// `speed`. A foot rolling over a corner (a heel strike, a push-off over the toes)
    /// turns about the corner on the floor while its centre swings: mac_walk1's right heel
    /// lands 2–3 mm up at 0.25–0.34 m/s while its centre moves 0.78–0.80 m/s, and CMU
    /// 135_02's toes push 1–10 mm into the floor at 0.2–0.4 m/s while the heel rises at
    /// 1.4 m/s. With `rolling`, such a foot touches when its lowest corner, followed from
    /// `before` to `after`, is slower than `speed`.
    pub fn foot_touches(
        &self,
        before: &[Vec3],
        now: &[Vec3],
        after: &[Vec3],
        frames: usize,
    ) -> bool {
        let Some(low) = (0..now.len()).min_by(|&i, &j| now[i].z.total_cmp(&now[j].z)) else {
            return false;
        };
        if now[low].z >= self.height {
            return false;
        }
        if frames == 0 {
            return true;
        }
        let per_s = self.rate / frames as f32;
        let centre = |c: &[Vec3]| c.iter().copied().sum::<Vec3>() / c.len() as f32;
        if (centre(after) - centre(before)).length() * per_s < self.speed {
            return true;
        }
        self.rolling
            && before.len() == now.len()
            && after.len() == now.len()
            && (after[low] - before[low]).length() * per_s < self.speed
    }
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
    steady_with(raw, rate, min_s, drop_short_runs)
}

/// As [`steady_contacts`], with the short runs taken left to right, as odori did before
/// 2026-12-21: a flipped run joins its neighbour and the next short run is flipped against
/// it, so alternating flickers come out shifted, not gone (see [`drop_short_runs`]). The
/// one-step filters and the simulation keep it because every `--physics` hand-over and
/// proof in the repository was searched from it (the one-step outputs of eight of the
/// fourteen files change with the fix; the dance's do not); with local steps the filter
/// uses [`steady_contacts`].
pub fn steady_contacts_left_to_right(raw: &[Contact], rate: f32, min_s: f32) -> Vec<Contact> {
    steady_with(raw, rate, min_s, drop_short_runs_left_to_right)
}

fn steady_with(
    raw: &[Contact],
    rate: f32,
    min_s: f32,
    drop: fn(&mut [bool], usize),
) -> Vec<Contact> {
    let min = ((min_s * rate).round() as usize).max(1);
    let mut out = raw.to_vec();
    for side in 0..2 {
        let get = |c: &Contact| if side == 0 { c.left } else { c.right };
        let mut v: Vec<bool> = out.iter().map(get).collect();
        drop(&mut v, min);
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

/// Runs shorter than `min` frames inside `v` take the state around them, the shortest
/// first (of two as short, the one not touching: a foot down in two of three frames is
/// down), until none is left. Taken left to right, a flipped run joined its neighbour and
/// the next short run was flipped against it, so alternating flickers came out shifted, not
/// gone: CMU 131_01's still left foot, 33–52 mm up, kept runs of 2 and 3 frames where the
/// minimum is 6, and the filter's polygon changed every few frames.
fn drop_short_runs(v: &mut [bool], min: usize) {
    loop {
        let mut runs = Vec::new();
        let mut i = 0;
        while i < v.len() {
            let j = (i..v.len()).find(|&j| v[j] != v[i]).unwrap_or(v.len());
            runs.push(i..j);
            i = j;
        }
        let inner = runs.len().saturating_sub(1);
        let shortest = runs
            .iter()
            .take(inner)
            .skip(1)
            .filter(|r| r.len() < min)
            .min_by_key(|r| (r.len(), v[r.start], r.start));
        let Some(r) = shortest.cloned() else {
            return;
        };
        let fill = !v[r.start];
        v[r].iter_mut().for_each(|x| *x = fill);
    }
}

/// Short runs inside `v` take the state around them, taken left to right (see
/// [`steady_contacts_left_to_right`]).
fn drop_short_runs_left_to_right(v: &mut [bool], min: usize) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 0.2 m × 0.1 m sole turned by `tilt` (radians, toe up) about its heel edge, the heel
    /// `lift` above the floor and `slide` forward.
    fn sole(tilt: f32, lift: f32, slide: f32) -> Vec<Vec3> {
        let toe = Vec3::new(0.2 * tilt.cos() + slide, 0.0, 0.2 * tilt.sin() + lift);
        let heel = Vec3::new(slide, 0.0, lift);
        let side = Vec3::new(0.0, 0.1, 0.0);
        vec![heel, toe, toe + side, heel + side]
    }

    #[test]
    fn a_foot_rolling_over_its_heel_touches_only_when_rolling_counts() {
        let judge = |rolling| Touch {
            height: 0.03,
            speed: 0.6,
            rate: 120.0,
            rolling,
        };
        // Heel strike: the toe comes down 0.3 → 0.1 rad over two frames, the heel still on
        // the floor; the sole centre moves about 1.2 m/s.
        let (before, now, after) = (
            sole(0.3, 0.002, 0.0),
            sole(0.2, 0.002, 0.0),
            sole(0.1, 0.002, 0.0),
        );
        assert!(!judge(false).foot_touches(&before, &now, &after, 2));
        assert!(judge(true).foot_touches(&before, &now, &after, 2));
        // A flat foot sliding at 1.2 m/s touches under neither rule.
        let (b, n, a) = (
            sole(0.0, 0.0, 0.0),
            sole(0.0, 0.0, 0.01),
            sole(0.0, 0.0, 0.02),
        );
        assert!(!judge(false).foot_touches(&b, &n, &a, 2));
        assert!(!judge(true).foot_touches(&b, &n, &a, 2));
        // The same roll 4 cm up is in the air.
        let (b, n, a) = (
            sole(0.3, 0.04, 0.0),
            sole(0.2, 0.04, 0.0),
            sole(0.1, 0.04, 0.0),
        );
        assert!(!judge(true).foot_touches(&b, &n, &a, 2));
        // A still, flat foot touches under both; a lone frame is at rest.
        let still = sole(0.0, 0.0, 0.0);
        assert!(judge(false).foot_touches(&still, &still, &still, 2));
        assert!(judge(false).foot_touches(&still, &still, &still, 0));
    }

    #[test]
    fn alternating_flickers_are_dropped_and_a_real_lift_is_kept() {
        let runs = |spec: &[(bool, usize)]| -> Vec<bool> {
            spec.iter()
                .flat_map(|&(x, n)| std::iter::repeat_n(x, n))
                .collect()
        };
        let (t, f) = (true, false);
        // Off 3, on 3, off 2 inside a stance: each is a flicker (minimum 6).
        let mut v = runs(&[(t, 20), (f, 3), (t, 3), (f, 2), (t, 20)]);
        drop_short_runs(&mut v, 6);
        assert!(v.iter().all(|&x| x), "{v:?}");
        // Off 3, on 1, off 4: the one frame on is the flicker, and the foot is up for 8.
        let mut v = runs(&[(t, 20), (f, 3), (t, 1), (f, 4), (t, 20)]);
        drop_short_runs(&mut v, 6);
        assert_eq!(v, runs(&[(t, 20), (f, 8), (t, 20)]));
        // The take's first and last runs are kept however short.
        let mut v = runs(&[(f, 2), (t, 20), (f, 1)]);
        drop_short_runs(&mut v, 6);
        assert_eq!(v, runs(&[(f, 2), (t, 20), (f, 1)]));
    }
}
