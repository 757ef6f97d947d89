//! Inverse kinematics by damped least squares over a chain of the humanoid's joints, with
//! joint limits, several weighted point targets, and a smoothness term that pulls toward a
//! reference pose (the previous frame), so a motion solved frame by frame does not jitter.
//! The Jacobian is analytic: a revolute joint moves a downstream point along `axis × r`.

use super::error::HumanoidError;
use super::model::Model;
use super::motion::Pose;
use glam::Vec3;

/// A point fixed in a link that should be at `target` (world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkTarget {
    pub link: usize,
    pub point: Vec3,
    pub target: Vec3,
    pub weight: f32,
}

/// The solver's tolerances and weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolver {
    /// Levenberg–Marquardt damping λ (metres): keeps steps finite near singularities.
    pub damping: f32,
    /// Weight μ of (q − q_reference)², per radian², against squared metres of error.
    pub smoothness: f32,
    pub max_iterations: usize,
    /// Stop when no angle changes by more than this (radians).
    pub tolerance: f32,
}

impl Default for IkSolver {
    fn default() -> Self {
        IkSolver {
            damping: 0.003,
            smoothness: 1e-6,
            max_iterations: 40,
            tolerance: 1e-5,
        }
    }
}

impl IkSolver {
    /// Moves `joints` of `pose` so the targets are met as well as limits allow. Returns the
    /// weighted RMS distance (metres) left.
    pub fn solve(
        &self,
        model: &Model,
        pose: &mut Pose,
        joints: &[usize],
        targets: &[IkTarget],
        reference: Option<&[f32]>,
    ) -> Result<f32, HumanoidError> {
        let n = joints.len();
        if n == 0 || targets.is_empty() {
            return Ok(0.0);
        }
        // affects[t][k]: joint k moves target t's link.
        let affects: Vec<Vec<bool>> = targets
            .iter()
            .map(|t| {
                joints
                    .iter()
                    .map(|&j| model.is_ancestor(model.joints[j].link, t.link))
                    .collect()
            })
            .collect();
        let mut err = 0.0;
        for _ in 0..self.max_iterations {
            let links = model.fk(pose)?;
            let mut jtj = vec![0.0f64; n * n];
            let mut jte = vec![0.0f64; n];
            let mut sum = 0.0f64;
            let mut wsum = 0.0f64;
            for (t, aff) in targets.iter().zip(&affects) {
                let p = links.point(t.link, t.point);
                let r = t.target - p;
                let w = t.weight as f64;
                sum += w * r.length_squared() as f64;
                wsum += w;
                let cols: Vec<Vec3> = joints
                    .iter()
                    .zip(aff)
                    .map(|(&j, &a)| {
                        if !a {
                            return Vec3::ZERO;
                        }
                        let l = model.joints[j].link;
                        let axis = links.0[l].transform_vector3(model.joints[j].axis);
                        axis.cross(p - links.origin(l))
                    })
                    .collect();
                for a in 0..n {
                    jte[a] += w * cols[a].dot(r) as f64;
                    for b in 0..n {
                        jtj[a * n + b] += w * cols[a].dot(cols[b]) as f64;
                    }
                }
            }
            err = (sum / wsum.max(1e-12)).sqrt() as f32;
            let lambda = (self.damping * self.damping) as f64;
            let mu = self.smoothness as f64;
            for a in 0..n {
                jtj[a * n + a] += lambda + if reference.is_some() { mu } else { 0.0 };
                if let Some(r) = reference {
                    let j = joints[a];
                    jte[a] -= mu * (pose.angles[j] - r[j]) as f64;
                }
            }
            let Some(step) = solve_linear(&mut jtj, &mut jte, n) else {
                break;
            };
            let mut biggest = 0.0f32;
            for (k, &j) in joints.iter().enumerate() {
                let jt = &model.joints[j];
                let old = pose.angles[j];
                let new = (old + step[k] as f32).clamp(jt.lower, jt.upper);
                biggest = biggest.max((new - old).abs());
                pose.angles[j] = new;
            }
            if biggest < self.tolerance {
                break;
            }
        }
        Ok(err)
    }
}

/// Solves `a x = b` (n × n, row-major) by Gaussian elimination with partial pivoting;
/// `None` when singular.
fn solve_linear(a: &mut [f64], b: &mut [f64], n: usize) -> Option<Vec<f64>> {
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))?;
        if a[p * n + c].abs() < 1e-15 {
            return None;
        }
        if p != c {
            for k in 0..n {
                a.swap(p * n + k, c * n + k);
            }
            b.swap(p, c);
        }
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r * n + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * n + r];
    }
    Some(x)
}

impl Model {
    /// Whether link `a` is `b` or one of its ancestors.
    pub fn is_ancestor(&self, a: usize, b: usize) -> bool {
        let mut cur = Some(b);
        while let Some(c) = cur {
            if c == a {
                return true;
            }
            cur = self.links[c].parent;
        }
        false
    }
}
