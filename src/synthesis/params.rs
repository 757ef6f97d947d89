//! The balance filter's settings, and their defaults: those of the filter `--physics`
//! judges and the proofs in the repository were searched from, so a default changed here
//! changes every hand-over.

/// The filter's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceParams {
    /// How far inside the polygon the ZMP must be (metres).
    pub margin: f64,
    /// A foot touches when its lowest sole corner is this close to the floor (metres)…
    pub contact_height: f32,
    /// …and its sole centre is slower than this (m/s).
    pub contact_speed: f32,
    /// …or, rolling over a corner (a heel strike, a push-off over the toes), its lowest
    /// corner is (see [`super::support::Touch::foot_touches`]); not with leg tasks, whose
    /// supports are flat phases. Off by default: it changes every file's contacts, and with
    /// them what `--physics` hands over and the proofs were searched from.
    pub rolling_contacts: bool,
    /// The most passes of ZMP → waist correction → legs. The filter stops sooner where it
    /// converges: every frame inside, eight passes without a gain, or its step spent. (At
    /// 40, CMU 85_12 was cut off still gaining: 98.95 % inside at 40 passes, 99.30 % when
    /// it stops by itself at 108.)
    pub iterations: usize,
    /// The largest total horizontal shift of the waist (metres).
    pub max_shift: f64,
    /// Gaussian σ (seconds) on the link paths before the ZMP's second differences.
    pub zmp_smoothing_s: f64,
    /// Contact or lift-off shorter than this is detector noise (seconds).
    pub contact_min_s: f32,
    /// Lay planted feet that stand on the ball or the toes flat, as a flat-footed robot
    /// must stand (see [`super::flat`]).
    pub flat_feet: bool,
    /// Re-plan the feet as leg tasks: every support one flat, still pose, every swing from
    /// one support to the next (see [`super::legtask`]); the swing legs are solved for
    /// their feet too.
    pub leg_tasks: bool,
    /// Shorten a pass's step only around the frames it threw out, not everywhere, and keep
    /// the pose of a frame whose step is spent (see [`super::steps`]); aim also at
    /// [`super::balance::WIDEST_AIM_WITH_LOCAL_STEPS`] times the margin; and first set
    /// down a still foot hovering just over the floor where the ZMP leans on it (see
    /// [`super::setdown`]; not with leg tasks).
    pub local_steps: bool,
}

/// The ZMP smoothing the filter, its report and the `.seq` export use (seconds).
pub const ZMP_SMOOTHING_S: f64 = 0.04;

impl Default for BalanceParams {
    fn default() -> Self {
        BalanceParams {
            margin: 0.01,
            contact_height: 0.03,
            contact_speed: 0.6,
            rolling_contacts: false,
            iterations: 160,
            max_shift: 0.2,
            zmp_smoothing_s: ZMP_SMOOTHING_S,
            contact_min_s: 0.05,
            flat_feet: false,
            leg_tasks: false,
            local_steps: false,
        }
    }
}

impl BalanceParams {
    /// Whether a foot rolling over a corner counts as touching. Leg tasks plan each support
    /// as one flat, still pose: a rolling foot is in its swing there, not on a support
    /// (counted as support, the rolling phases squeezed the swings: the 01_01 BVH's plan
    /// threw the ZMP 3.15 m out, and eight of fourteen files came back unchanged).
    pub fn rolls(&self) -> bool {
        self.rolling_contacts && !self.leg_tasks
    }
}
