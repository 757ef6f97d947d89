//! A motion (or the calibration scene) rendered frame by frame in a stereo layout, each
//! image handed to whoever writes it: `odori render` writes PNGs, `odori export` feeds a
//! video encoder. The scenes, the balance marks and the image numbering live here once.

use super::headless::{Headless, HeadlessError};
use super::scene::{balance_overlay, calibration_scene, humanoid_scene};
use super::{RgbaImage, Scene};
use crate::humanoid::{Model, Motion};
use crate::stereo::{ImagePlan, StagePlacement, StereoRig};
use crate::synthesis::balance::{self, BalanceParams};
use crate::synthesis::support::SupportPolygon;
use crate::synthesis::zmp::{self, ZmpTrack};
use crate::synthesis::SynthesisError;

/// The marks of `--overlay balance`: per frame the centre of mass's projection, the ZMP
/// and the support polygon, as the balance filter sees them.
pub struct BalanceMarks {
    track: ZmpTrack,
    polygons: Vec<Option<SupportPolygon>>,
}

impl BalanceMarks {
    pub fn of(model: &Model, motion: &Motion) -> Result<BalanceMarks, SynthesisError> {
        let p = BalanceParams::default();
        let track = zmp::zmp_smoothed(model, motion, p.zmp_smoothing_s)?;
        let contacts = balance::filter_contacts(model, motion, &p)?;
        let polygons = balance::support_polygons(model, motion, &contacts, &p)?;
        Ok(BalanceMarks { track, polygons })
    }
}

/// How far beside the dancer a second motion is drawn, metres.
pub const BESIDE_M: f32 = 1.0;

/// What the images show.
pub enum Show<'a> {
    /// Three unlit spheres at known screen positions, to check the stereo geometry.
    Calibration,
    /// The humanoid performing `motion` at `placement`, with balance marks if given, and
    /// `beside` (another motion, frame for frame: the simulated robot, say) one metre to
    /// the dancer's left in paler colours.
    Motion {
        model: &'a Model,
        motion: &'a Motion,
        placement: StagePlacement,
        balance: Option<BalanceMarks>,
        beside: Option<&'a Motion>,
    },
}

impl Show<'_> {
    /// The scene of motion frame `f`.
    pub fn scene(&self, gpu: &Headless, f: usize) -> Result<Scene, HeadlessError> {
        let (model, motion, placement, balance, beside) = match self {
            Show::Calibration => return Ok(calibration_scene(gpu.library.sphere)),
            Show::Motion {
                model,
                motion,
                placement,
                balance,
                beside,
            } => (model, motion, placement, balance, beside),
        };
        let links = model.fk(&motion.frames[f])?;
        let mut scene = humanoid_scene(model, &links, placement);
        if let Some(other) = beside.filter(|m| !m.is_empty()) {
            let links = model.fk(&other.frames[f.min(other.len() - 1)])?;
            // The stage turns the dancer's mean heading toward the audience, so the
            // dancer's left is the stage's sideways axis.
            let heading = -placement.yaw;
            let side = glam::Vec3::new(-heading.sin(), heading.cos(), 0.0) * BESIDE_M;
            let shift = glam::Affine3A::from_translation(side);
            for mut o in humanoid_scene(model, &links, placement).objects {
                o.transform = shift * o.transform;
                let c = o.colour;
                o.colour = [0.5 + 0.5 * c[0], 0.5 + 0.5 * c[1], 0.5 + 0.5 * c[2], c[3]];
                scene.objects.push(o);
            }
        }
        if let Some(b) = balance {
            let z = b.track.frames[f];
            let poly: Vec<glam::Vec2> = b.polygons[f]
                .iter()
                .flat_map(|p| p.vertices.iter().map(|v| v.as_vec2()))
                .collect();
            let marks =
                balance_overlay(gpu.library.sphere, z.com.as_vec3(), z.zmp.as_vec3(), &poly);
            scene.objects.extend(marks);
        }
        Ok(scene)
    }
}

/// Renders `frames` — (output frame, motion frame) pairs — in every plan of the layout and
/// hands each image to `sink` with its number (output frame × plans + plan), in order.
/// `sink` returns false to stop early. Returns how many images it handed over.
pub fn render_frames<E: From<HeadlessError>>(
    gpu: &mut Headless,
    show: &Show<'_>,
    frames: &[(usize, usize)],
    plans: &[ImagePlan],
    rig: &StereoRig,
    mut sink: impl FnMut(usize, RgbaImage) -> Result<bool, E>,
) -> Result<usize, E> {
    let mut sent = 0;
    for &(k, f) in frames {
        let scene = show.scene(gpu, f)?;
        for (p, plan) in plans.iter().enumerate() {
            let image = gpu.render(plan, &scene, rig).map_err(HeadlessError::from)?;
            if !sink(k * plans.len() + p, image)? {
                return Ok(sent);
            }
            sent += 1;
        }
    }
    Ok(sent)
}
