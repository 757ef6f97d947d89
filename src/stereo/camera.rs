use super::StereoError;
use glam::{Mat4, Vec3, Vec4Swizzles};

/// Which eye an image is for. `Centre` is the monoscopic view from between the eyes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Eye {
    Left,
    Right,
    Centre,
}

impl Eye {
    /// The other eye (`Centre` stays).
    pub fn other(self) -> Eye {
        match self {
            Eye::Left => Eye::Right,
            Eye::Right => Eye::Left,
            Eye::Centre => Eye::Centre,
        }
    }
}

/// The physical set-up: a flat screen, a viewer centred in front of it, and the separation
/// of the two eye cameras. All in metres, in the *screen frame*: origin at the screen's
/// centre, x right, y up, z toward the viewer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StereoRig {
    pub screen_width: f32,
    pub screen_height: f32,
    /// Distance from the eyes to the screen plane.
    pub viewer_distance: f32,
    /// Distance between the two eye cameras.
    pub eye_separation: f32,
    /// The viewer's real interpupillary distance: on-screen positive parallax beyond it
    /// makes the eyes diverge. Only the parallax budget uses it.
    pub viewer_ipd: f32,
    /// Near and far clip distances from the eyes.
    pub near: f32,
    pub far: f32,
}

impl Default for StereoRig {
    /// A 3.2 m × 1.8 m (16:9) screen seen from 4 m, adult eyes.
    fn default() -> Self {
        StereoRig {
            screen_width: 3.2,
            screen_height: 1.8,
            viewer_distance: 4.0,
            eye_separation: 0.065,
            viewer_ipd: 0.065,
            near: 0.1,
            far: 100.0,
        }
    }
}

/// View and projection of one eye; `view_proj` maps screen-frame points to clip space
/// (wgpu's depth range 0..1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EyeCamera {
    pub eye: Eye,
    /// Eye position in the screen frame.
    pub position: Vec3,
    pub view: Mat4,
    pub proj: Mat4,
}

impl EyeCamera {
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// Where a screen-frame point lands on the screen plane, in normalised device
    /// coordinates (x, y in −1..1, y up), or `None` behind the eye.
    pub fn project_ndc(&self, p: Vec3) -> Option<glam::Vec2> {
        let c = self.view_proj() * p.extend(1.0);
        (c.w > 0.0).then(|| c.xy() / c.w)
    }
}

/// The range of on-screen parallax a scene produces, and whether it breaks the budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallaxReport {
    /// Most negative (crossed, in front of the screen) parallax in metres on the screen.
    pub min: f32,
    /// Most positive (behind the screen) parallax in metres.
    pub max: f32,
    /// `max` beyond the viewer's interpupillary distance: the eyes would diverge.
    pub diverges: bool,
}

impl StereoRig {
    /// Checks every parameter; the error names the first bad one.
    pub fn check(self) -> Result<StereoRig, StereoError> {
        let pos = |name, value: f32| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(StereoError::BadParameter {
                    name,
                    value,
                    rule: "a positive number of metres",
                })
            }
        };
        pos("screen width", self.screen_width)?;
        pos("screen height", self.screen_height)?;
        pos("screen distance", self.viewer_distance)?;
        pos("viewer ipd", self.viewer_ipd)?;
        pos("near", self.near)?;
        if !(self.eye_separation.is_finite() && self.eye_separation >= 0.0) {
            return Err(StereoError::BadParameter {
                name: "eye separation",
                value: self.eye_separation,
                rule: "zero or a positive number of metres",
            });
        }
        if self.eye_separation > 0.5 {
            return Err(StereoError::BadParameter {
                name: "eye separation",
                value: self.eye_separation,
                rule: "at most 0.5 m",
            });
        }
        if !(self.far.is_finite() && self.far > self.near) {
            return Err(StereoError::BadParameter {
                name: "far",
                value: self.far,
                rule: "beyond near",
            });
        }
        if self.near >= self.viewer_distance {
            return Err(StereoError::BadParameter {
                name: "near",
                value: self.near,
                rule: "closer to the eyes than the screen",
            });
        }
        Ok(self)
    }

    /// Position of an eye in the screen frame.
    pub fn eye_position(&self, eye: Eye) -> Vec3 {
        let half = 0.5 * self.eye_separation;
        let x = match eye {
            Eye::Left => -half,
            Eye::Right => half,
            Eye::Centre => 0.0,
        };
        Vec3::new(x, 0.0, self.viewer_distance)
    }

    /// The eye's camera: looking straight at the screen plane (parallel to the other
    /// eye's), with an asymmetric frustum through the screen's four edges, so that both
    /// eyes see exactly the screen rectangle and points on it have zero parallax.
    pub fn camera(&self, eye: Eye) -> EyeCamera {
        let e = self.eye_position(eye);
        let view = glam::camera::rh::view::look_to_mat4(e, Vec3::NEG_Z, Vec3::Y);
        let k = self.near / self.viewer_distance;
        let left = (-0.5 * self.screen_width - e.x) * k;
        let right = (0.5 * self.screen_width - e.x) * k;
        let bottom = -0.5 * self.screen_height * k;
        let top = 0.5 * self.screen_height * k;
        let proj =
            glam::camera::rh::proj::directx::frustum(left, right, bottom, top, self.near, self.far);
        EyeCamera {
            eye,
            position: e,
            view,
            proj,
        }
    }

    /// On-screen parallax (right image minus left image, metres) of a point at depth `z`
    /// in the screen frame: `e·(−z)/(D − z)`. Positive behind the screen.
    pub fn parallax(&self, z: f32) -> f32 {
        self.eye_separation * (-z) / (self.viewer_distance - z)
    }

    /// Parallax in pixels for an eye image `width_px` wide spanning the screen.
    pub fn parallax_px(&self, z: f32, width_px: u32) -> f32 {
        self.parallax(z) * width_px as f32 / self.screen_width
    }

    /// The parallax range of a set of screen-frame points (e.g. the corners of the scene's
    /// bounds) and whether it exceeds the viewer's interpupillary distance.
    pub fn parallax_budget(&self, points: impl IntoIterator<Item = Vec3>) -> ParallaxReport {
        let (mut min, mut max) = (f32::INFINITY, f32::NEG_INFINITY);
        for p in points {
            if p.z >= self.viewer_distance {
                continue; // behind the viewer: never drawn
            }
            let q = self.parallax(p.z);
            min = min.min(q);
            max = max.max(q);
        }
        if min > max {
            min = 0.0;
            max = 0.0;
        }
        ParallaxReport {
            min,
            max,
            diverges: max > self.viewer_ipd,
        }
    }
}
