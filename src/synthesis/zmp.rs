//! The zero moment point of a humanoid motion, multi-body: every link's mass, centre of mass
//! and rotational inertia, with linear accelerations and angular-momentum rates from central
//! differences over frames. For link i with mass m_i at c_i and angular momentum L_i about
//! its centre of mass (world frame), gravity g along −z:
//!
//! `x_zmp = (Σ m_i (z̈_i + g) x_i − Σ m_i ẍ_i z_i − Σ L̇_iy) / Σ m_i (z̈_i + g)`
//! `y_zmp = (Σ m_i (z̈_i + g) y_i − Σ m_i ÿ_i z_i + Σ L̇_ix) / Σ m_i (z̈_i + g)`
//!
//! (Kajita et al., *Introduction to Humanoid Robotics*, eq. 3.49), on the floor z = 0.

use crate::humanoid::{HumanoidError, Model, Motion};
use glam::{DMat3, DVec3};

/// Standard gravity, m/s².
pub const G: f64 = 9.80665;

/// The ZMP and centre of mass of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZmpFrame {
    /// On the floor (z = 0), metres.
    pub zmp: DVec3,
    pub com: DVec3,
    /// The vertical ground reaction as a fraction of the body's weight, Σ m_i (z̈_i + g) /
    /// (M g): 1 standing still, 0 in free fall. Where it is small (pushing off into the
    /// air, landing from it) a small moment moves the ZMP far.
    pub load: f64,
}

/// ZMP per frame of a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ZmpTrack {
    pub frame_rate: f64,
    pub frames: Vec<ZmpFrame>,
}

struct LinkState {
    com: DVec3,
    /// Angular momentum about the link's centre of mass, world frame (per unit time step
    /// differences are taken later).
    rot: DMat3,
}

/// The ZMP of every frame, exactly as the motion's frames give it. Accelerations use
/// central differences (the nearest interior frame's at the ends); a motion of one frame is
/// static.
pub fn zmp(model: &Model, motion: &Motion) -> Result<ZmpTrack, HumanoidError> {
    zmp_smoothed(model, motion, 0.0)
}

/// As [`zmp`], with every link's centre-of-mass path and angular momentum smoothed by a
/// Gaussian of `sigma_s` seconds before differentiating. A capture's millimetre jitter at
/// 120 frames/s is metres per second squared once differentiated twice; a robot's
/// controller does not follow it either. 0 means no smoothing.
pub fn zmp_smoothed(
    model: &Model,
    motion: &Motion,
    sigma_s: f64,
) -> Result<ZmpTrack, HumanoidError> {
    let n = motion.len();
    let rate = motion.frame_rate as f64;
    let dt = 1.0 / rate;
    let mut states: Vec<Vec<LinkState>> = Vec::with_capacity(n);
    for pose in &motion.frames {
        let t = model.fk(pose)?;
        states.push(
            model
                .links
                .iter()
                .zip(&t.0)
                .map(|(l, x)| LinkState {
                    com: x.transform_point3(l.com).as_dvec3(),
                    rot: DMat3::from_cols(
                        x.matrix3.x_axis.as_dvec3(),
                        x.matrix3.y_axis.as_dvec3(),
                        x.matrix3.z_axis.as_dvec3(),
                    ),
                })
                .collect(),
        );
    }
    let masses: Vec<f64> = model.links.iter().map(|l| l.mass as f64).collect();
    let inertia: Vec<DMat3> = model
        .links
        .iter()
        .map(|l| DMat3::from_diagonal(l.inertia.as_dvec3()))
        .collect();
    let total: f64 = masses.iter().sum();
    let links = masses.len();
    // Angular velocity of link i at frame f from R(f−1), R(f+1): Ṙ Rᵀ = [ω]×, the skew
    // matrix whose (row z, column y) entry is +ω_x, (x, z) is +ω_y and (y, x) is +ω_z.
    // glam's `a_axis.b` is column a, row b.
    // Leading frames cut off from the take (a T-pose) are held still, and the take's own
    // paths are smoothed and differentiated without them.
    let start = motion.first_continuous_frame();
    let omega = |f: usize, i: usize| -> DVec3 {
        if f < start || n - start < 2 {
            return DVec3::ZERO;
        }
        let (a, b) = (f.saturating_sub(1).max(start), (f + 1).min(n - 1));
        let rdot = (states[b][i].rot - states[a][i].rot) * (1.0 / ((b - a) as f64 * dt));
        let w = rdot * states[f][i].rot.transpose();
        DVec3::new(
            0.5 * (w.y_axis.z - w.z_axis.y),
            0.5 * (w.z_axis.x - w.x_axis.z),
            0.5 * (w.x_axis.y - w.y_axis.x),
        )
    };
    // Per link: centre-of-mass path and angular momentum path, optionally smoothed.
    let mut com: Vec<Vec<DVec3>> = Vec::with_capacity(links);
    let mut mom: Vec<Vec<DVec3>> = Vec::with_capacity(links);
    for i in 0..links {
        let c: Vec<DVec3> = (0..n).map(|f| states[f][i].com).collect();
        let l: Vec<DVec3> = (0..n)
            .map(|f| {
                let r = states[f][i].rot;
                r * inertia[i] * r.transpose() * omega(f, i)
            })
            .collect();
        if sigma_s > 0.0 {
            let smooth = |x: &[DVec3]| {
                let mut out = x[..start].to_vec();
                out.extend(crate::analysis::smooth::gaussian_through_ends(
                    &x[start..],
                    sigma_s,
                    rate,
                ));
                out
            };
            com.push(smooth(&c));
            mom.push(smooth(&l));
        } else {
            com.push(c);
            mom.push(l);
        }
    }
    let mut frames = Vec::with_capacity(n);
    for f in 0..n {
        let (a, b) = (f.saturating_sub(1).max(start), (f + 1).min(n - 1));
        let still = f < start || n - start < 3;
        let (mut num_x, mut num_y, mut den) = (0.0, 0.0, 0.0);
        let mut centre = DVec3::ZERO;
        for (i, &m) in masses.iter().enumerate() {
            let c = com[i][f];
            centre += m * states[f][i].com;
            let acc = if still {
                DVec3::ZERO
            } else {
                // Ends: the acceleration of the nearest interior frame.
                let k = f.clamp(start + 1, n - 2);
                (com[i][k + 1] - 2.0 * com[i][k] + com[i][k - 1]) / (dt * dt)
            };
            let ldot = if still {
                DVec3::ZERO
            } else {
                (mom[i][b] - mom[i][a]) / ((b - a) as f64 * dt)
            };
            let w = m * (acc.z + G);
            num_x += w * c.x - m * acc.x * c.z - ldot.y;
            num_y += w * c.y - m * acc.y * c.z + ldot.x;
            den += w;
        }
        let centre = centre / total;
        // Near free fall the vertical force vanishes and the ZMP is undefined: report the
        // centre of mass's projection (such frames have no support to judge anyway).
        let zmp = if den.abs() < 0.05 * total * G {
            DVec3::new(centre.x, centre.y, 0.0)
        } else {
            DVec3::new(num_x / den, num_y / den, 0.0)
        };
        frames.push(ZmpFrame {
            zmp,
            com: centre,
            load: den / (total * G),
        });
    }
    Ok(ZmpTrack {
        frame_rate: motion.frame_rate as f64,
        frames,
    })
}
