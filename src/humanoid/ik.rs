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
    /// The largest change of any angle in one iteration (radians); a larger step is scaled
    /// down, and the pose with the least error seen is the answer. Without it a target out
    /// of reach (a leg near straight, a joint at its limit) takes the undamped step to the
    /// other end of the joints' range.
    pub max_step: f32,
}

impl Default for IkSolver {
    fn default() -> Self {
        IkSolver {
            damping: 0.003,
            smoothness: 1e-6,
            max_iterations: 40,
            tolerance: 1e-5,
            max_step: f32::INFINITY,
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
        let careful = self.max_step.is_finite();
        let mut best: Option<(f32, Vec<f32>)> = None;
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
            if careful && best.as_ref().is_none_or(|b| err < b.0) {
                best = Some((err, pose.angles.clone()));
            }
            let lambda = (self.damping * self.damping) as f64;
            let mu = self.smoothness as f64;
            for a in 0..n {
                jtj[a * n + a] += lambda + if reference.is_some() { mu } else { 0.0 };
                if let Some(r) = reference {
                    let j = joints[a];
                    jte[a] -= mu * (pose.angles[j] - r[j]) as f64;
                }
            }
            let Some(mut step) = solve_linear(&mut jtj, &mut jte, n) else {
                break;
            };
            let largest = step.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if largest > self.max_step as f64 {
                let scale = self.max_step as f64 / largest;
                step.iter_mut().for_each(|x| *x *= scale);
            }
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
        if careful {
            // The last step's pose against the best seen.
            let links = model.fk(pose)?;
            let (mut sum, mut wsum) = (0.0f64, 0.0f64);
            for t in targets {
                let w = t.weight as f64;
                sum += w * (links.point(t.link, t.point) - t.target).length_squared() as f64;
                wsum += w;
            }
            err = (sum / wsum.max(1e-12)).sqrt() as f32;
            if let Some((e, angles)) = best {
                if e < err {
                    for &j in joints {
                        pose.angles[j] = angles[j];
                    }
                    err = e;
                }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A foot asked to be half a metre below where a straight leg reaches: the careful
    /// solver ends no further from it than it started, inside the joints' limits.
    #[test]
    fn a_careful_solve_out_of_reach_never_ends_further_away() {
        let model = Model::builtin().unwrap();
        let foot = model.link_index("left_ankle_roll").unwrap();
        let joints: Vec<usize> = [
            "hip_yaw",
            "hip_roll",
            "hip_pitch",
            "knee_pitch",
            "ankle_pitch",
            "ankle_roll",
        ]
        .iter()
        .map(|j| model.joint_index(&format!("left_{j}")).unwrap())
        .collect();
        let mut pose = Pose::rest();
        pose.angles[joints[3]] = 0.3;
        let links = model.fk(&pose).unwrap();
        let probes = [
            Vec3::ZERO,
            Vec3::new(0.1, 0.0, 0.0),
            Vec3::new(0.0, 0.05, 0.0),
        ];
        let targets: Vec<IkTarget> = probes
            .iter()
            .map(|&p| IkTarget {
                link: foot,
                point: p,
                // Down and turned: out of reach, and the ankle past its range.
                target: links.point(foot, p) - Vec3::Z * 0.5 + Vec3::new(0.0, 0.0, p.x * 2.0),
                weight: 1.0,
            })
            .collect();
        let distance = |pose: &Pose| {
            let t = model.fk(pose).unwrap();
            let s: f32 = targets
                .iter()
                .map(|g| (t.point(g.link, g.point) - g.target).length_squared())
                .sum();
            (s / targets.len() as f32).sqrt()
        };
        let start = distance(&pose);
        let reference = pose.angles.clone();
        let solver = IkSolver {
            max_iterations: 80,
            max_step: 0.1,
            ..IkSolver::default()
        };
        let err = solver
            .solve(&model, &mut pose, &joints, &targets, Some(&reference))
            .unwrap();
        let end = distance(&pose);
        assert!((end - err).abs() < 1e-4, "reported {err}, measured {end}");
        assert!(end <= start + 1e-6, "{start} → {end}");
        for &j in &joints {
            let jt = &model.joints[j];
            assert!((jt.lower..=jt.upper).contains(&pose.angles[j]));
        }
    }
}
