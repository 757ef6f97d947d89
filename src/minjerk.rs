//! The minimum-jerk profiles of SPEC §3 (and of the retargeting's spread joint jumps). A point moved from rest to rest in time T with the
//! least integrated squared jerk follows `s(t) = 10t³ − 15t⁴ + 6t⁵`, whose speed is the
//! bell the paper asks of the free foot. Where a quantity is already moving at a join
//! (waist, arms), the same quintic with the boundary velocities matched keeps the velocity
//! continuous: it is the minimum-jerk curve for those end conditions (zero end accelerations).

/// The rest-to-rest profile on `t ∈ [0, 1]` (clamped).
pub fn s(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// Its derivative with respect to `t`.
pub fn ds(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    30.0 * t * t * (1.0 - t) * (1.0 - t)
}

/// A smooth bump, 0 with zero slope and curvature at both ends and 1 at `t = 0.5`:
/// the free foot's lift off the floor.
pub fn bump(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    64.0 * (t * (1.0 - t)).powi(3)
}

/// The quintic from `x0` (velocity `v0`, per second) to `x1` (velocity `v1`) over
/// `duration` seconds, with zero accelerations at both ends, evaluated at `t ∈ [0, 1]`.
pub fn quintic(x0: f64, v0: f64, x1: f64, v1: f64, duration: f64, t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    let (t3, t4, t5) = (t * t * t, t * t * t * t, t * t * t * t * t);
    let h0 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
    let h1 = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
    let h2 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
    let h3 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
    h0 * x0 + h1 * v0 * duration + h2 * x1 + h3 * v1 * duration
}

/// The peak speed of a rest-to-rest move of `distance` in `duration`: 1.875 d / T.
pub fn peak_speed(distance: f64, duration: f64) -> f64 {
    1.875 * distance / duration
}

/// An orientation from `qa` (turning at `wa`, rad/s, world axes) to `qb` (turning at
/// `wb`) over `duration` seconds, at `t ∈ [0, 1]`: each end's orientation carried on at its
/// own angular velocity, fading out before it is let go (`h(t) = t(1 − τ)²`, so neither
/// runs away over a long join), and the two blended by slerp along `s(τ)`. Since `s` has
/// zero slope and curvature at both ends, the blend has exactly each end's angular
/// velocity there: a seam keeps turning as the dance does, where a rest-to-rest slerp
/// would stop it.
pub fn blend_rotation(
    qa: glam::Quat,
    wa: glam::Vec3,
    qb: glam::Quat,
    wb: glam::Vec3,
    duration: f64,
    t: f64,
) -> glam::Quat {
    let t = t.clamp(0.0, 1.0);
    let carry = |w: glam::Vec3, seconds: f64| {
        let angle = w.length() * seconds as f32;
        if angle.abs() < 1e-9 {
            glam::Quat::IDENTITY
        } else {
            glam::Quat::from_axis_angle(w.normalize(), angle)
        }
    };
    let from_a = carry(wa, duration * t * (1.0 - t) * (1.0 - t)) * qa;
    let from_b = carry(wb, -duration * (1.0 - t) * t * t) * qb;
    // The shorter way between them.
    let from_b = if from_a.dot(from_b) < 0.0 {
        -from_b
    } else {
        from_b
    };
    from_a.slerp(from_b, s(t) as f32).normalize()
}

/// The angular velocity (rad/s, world axes) that turns `q0` into `q1` in `dt` seconds.
pub fn angular_velocity(q0: glam::Quat, q1: glam::Quat, dt: f64) -> glam::Vec3 {
    let mut d = q1 * q0.inverse();
    if d.w < 0.0 {
        d = -d;
    }
    let (axis, angle) = d.normalize().to_axis_angle();
    if angle.abs() < 1e-9 || !axis.is_finite() {
        return glam::Vec3::ZERO;
    }
    axis * (angle / dt as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle() {
        assert_eq!(s(0.0), 0.0);
        assert!((s(1.0) - 1.0).abs() < 1e-12);
        assert!((s(0.5) - 0.5).abs() < 1e-12);
        assert!((ds(0.5) - 1.875).abs() < 1e-12);
        assert!((bump(0.5) - 1.0).abs() < 1e-12);
        // The quintic honours its end velocities (finite differences).
        let h = 1e-6;
        let q = |t| quintic(1.0, 2.0, 3.0, -1.0, 0.5, t);
        assert!(((q(h) - q(0.0)) / (h * 0.5) - 2.0).abs() < 1e-4);
        assert!(((q(1.0) - q(1.0 - h)) / (h * 0.5) + 1.0).abs() < 1e-4);
        assert!((q(1.0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn the_rotation_blend_keeps_both_angular_velocities() {
        use glam::{Quat, Vec3};
        let (qa, qb) = (
            Quat::from_rotation_z(0.3),
            Quat::from_rotation_y(0.4) * Quat::from_rotation_z(1.2),
        );
        let (wa, wb) = (Vec3::new(0.0, 0.0, 2.0), Vec3::new(0.5, -1.0, 1.5));
        let span = 0.8;
        let q = |t| blend_rotation(qa, wa, qb, wb, span, t);
        assert!(q(0.0).angle_between(qa) < 1e-5);
        assert!(q(1.0).angle_between(qb) < 1e-5);
        let h = 1e-3;
        let w0 = angular_velocity(q(0.0), q(h), h * span);
        let w1 = angular_velocity(q(1.0 - h), q(1.0), h * span);
        assert!((w0 - wa).length() < 0.02, "{w0} against {wa}");
        assert!((w1 - wb).length() < 0.02, "{w1} against {wb}");
    }
}
