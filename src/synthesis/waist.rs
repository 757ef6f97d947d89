//! The waist's two constraints in the balance filter: how far it may go before a planted
//! leg over-stretches (the legs' reach), and the shift that moves the ZMP by a wanted
//! amount under the cart-table relation `Δp = Δx − (z_c/g) Δẍ`, solved over all frames at
//! once (a tridiagonal system).

use super::feet::{Feet, Side};
use super::SynthesisError;
use crate::humanoid::Model;
use glam::Vec3;

/// Each leg's hip joint (in the waist frame), ankle (in the foot frame) and full reach.
pub(super) struct Reach {
    hip: [Vec3; 2],
    ankle: [Vec3; 2],
    length: [f32; 2],
}

impl Reach {
    pub(super) fn new(model: &Model, feet: &Feet) -> Result<Reach, SynthesisError> {
        let rest = model.fk(&crate::humanoid::Pose::rest())?;
        let root = rest.0[0].inverse();
        let mut r = Reach {
            hip: [Vec3::ZERO; 2],
            ankle: [Vec3::ZERO; 2],
            length: [0.0; 2],
        };
        for side in [Side::Left, Side::Right] {
            let i = side.index();
            let hip = model.joints[feet.leg_joints[i][0]].link;
            let knee = model.joints[feet.leg_joints[i][3]].link;
            let ankle = model.joints[feet.leg_joints[i][4]].link;
            r.hip[i] = root.transform_point3(rest.origin(hip));
            r.ankle[i] = rest.0[feet.link[i]]
                .inverse()
                .transform_point3(rest.origin(ankle));
            r.length[i] = (rest.origin(knee) - rest.origin(hip)).length()
                + (rest.origin(ankle) - rest.origin(knee)).length();
        }
        Ok(r)
    }

    /// How far the waist must come down so a planted foot stays within 99 % of its leg's
    /// reach.
    pub(super) fn drop(
        &self,
        pose: &crate::humanoid::Pose,
        side: Side,
        foot: &glam::Affine3A,
    ) -> f32 {
        self.drop_within(pose, side, foot, 0.99)
    }

    /// How far the waist must come down so a planted foot stays within `fraction` of its
    /// leg's reach.
    pub(super) fn drop_within(
        &self,
        pose: &crate::humanoid::Pose,
        side: Side,
        foot: &glam::Affine3A,
        fraction: f32,
    ) -> f32 {
        let i = side.index();
        let hip = pose.root_position + pose.root_orientation * self.hip[i];
        let ankle = foot.transform_point3(self.ankle[i]);
        let d = hip - ankle;
        let (h, v, l) = (d.truncate().length(), d.z, fraction * self.length[i]);
        if h >= l {
            return v.max(0.0);
        }
        (v - (l * l - h * h).sqrt()).max(0.0)
    }
}

/// Solves `(1 + 2k_i) x_i − k_i (x_{i−1} + x_{i+1}) = d_i` with zero-slope ends (Thomas).
pub(super) fn solve_compensation(k: &[f64], d: &[f64]) -> Vec<f64> {
    let n = d.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return vec![d[0]];
    }
    let diag = |i: usize| {
        1.0 + if i == 0 || i == n - 1 {
            k[i]
        } else {
            2.0 * k[i]
        }
    };
    let mut c = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut b = diag(0);
    c[0] = -k[0] / b;
    y[0] = d[0] / b;
    for i in 1..n {
        b = diag(i) + k[i] * c[i - 1];
        c[i] = -k[i] / b;
        y[i] = (d[i] + k[i] * y[i - 1]) / b;
    }
    for i in (0..n - 1).rev() {
        y[i] -= c[i] * y[i + 1];
    }
    y
}
