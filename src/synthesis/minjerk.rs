//! The minimum-jerk profiles of SPEC §3. A point moved from rest to rest in time T with the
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
}
