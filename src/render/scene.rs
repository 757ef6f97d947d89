//! What one frame shows, as plain data the renderer consumes: meshes by id with their
//! world transforms and colours, the floor, the stage placement and the lights. Built
//! without a GPU, so scene composition is testable anywhere.

use crate::humanoid::geometry::{ellipsoid, TriMesh};
use crate::humanoid::{LinkTransforms, Model};
use crate::stereo::{StagePlacement, StereoRig};
use glam::{Affine3A, Mat4, Vec2, Vec3};

/// Index into the renderer's mesh library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MeshId(pub usize);

/// One mesh drawn once.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    pub mesh: MeshId,
    /// Object → world.
    pub transform: Affine3A,
    /// Linear RGBA.
    pub colour: [f32; 4],
    /// Drawn in its flat colour, without lighting (calibration markers).
    pub unlit: bool,
    pub casts_shadow: bool,
}

/// The stage floor, a square in the world's z = 0 plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floor {
    pub centre: Vec2,
    pub half_size: f32,
    /// Grid spacing in metres (major lines every 4).
    pub spacing: f32,
}

/// Everything one frame shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub objects: Vec<SceneObject>,
    pub floor: Option<Floor>,
    /// Linear RGB.
    pub background: [f32; 3],
    /// World → screen frame.
    pub screen_from_world: Affine3A,
    /// Direction toward the key light in the screen frame.
    pub key_light: Vec3,
    /// Opacity of the floor shadows (0: none).
    pub shadow_opacity: f32,
}

/// The meshes a renderer must hold to draw humanoid and calibration scenes: the model's
/// link meshes, in the model's order, then one unit sphere.
pub struct MeshLibrary {
    pub meshes: Vec<TriMesh>,
    pub sphere: MeshId,
}

impl MeshLibrary {
    pub fn for_model(model: &Model) -> MeshLibrary {
        let mut meshes: Vec<TriMesh> = model.meshes.iter().map(|m| m.mesh.clone()).collect();
        let sphere = MeshId(meshes.len());
        meshes.push(ellipsoid(Vec3::ZERO, Vec3::ONE, 24, 32));
        MeshLibrary { meshes, sphere }
    }
}

/// The default key light: from above, the audience's left, in front of the screen.
pub const KEY_LIGHT: Vec3 = Vec3::new(-0.45, 0.8, 0.5);

/// The humanoid posed by `links` on the stage.
pub fn humanoid_scene(model: &Model, links: &LinkTransforms, placement: &StagePlacement) -> Scene {
    let objects = model
        .links
        .iter()
        .zip(&links.0)
        .filter_map(|(l, t)| {
            l.mesh.map(|m| SceneObject {
                mesh: MeshId(m),
                transform: *t,
                colour: model.meshes[m].colour,
                unlit: false,
                casts_shadow: true,
            })
        })
        .collect();
    Scene {
        objects,
        floor: Some(Floor {
            centre: placement.centre.truncate(),
            half_size: 4.0,
            spacing: 0.5,
        }),
        background: [0.012, 0.013, 0.018],
        screen_from_world: placement.screen_from_world(),
        key_light: KEY_LIGHT,
        shadow_opacity: 0.55,
    }
}

/// Radius of the calibration spheres (metres).
pub const CALIBRATION_RADIUS: f32 = 0.03;

/// The calibration spheres: colour (linear RGB) and position in the screen frame.
pub const CALIBRATION_SPHERES: [([f32; 3], Vec3); 3] = [
    ([1.0, 0.0, 0.0], Vec3::new(0.0, 0.0, 0.0)),
    ([0.0, 1.0, 0.0], Vec3::new(-0.4, 0.2, -1.0)),
    ([0.0, 0.0, 1.0], Vec3::new(0.4, -0.2, 0.5)),
];

/// The calibration scene: on black, three unlit spheres at known screen-frame positions,
/// to check measured parallax against `e·(−z)/(D − z)`.
pub fn calibration_scene(sphere: MeshId) -> Scene {
    let objects = CALIBRATION_SPHERES
        .iter()
        .map(|&(rgb, p)| SceneObject {
            mesh: sphere,
            transform: Affine3A::from_scale_rotation_translation(
                Vec3::splat(CALIBRATION_RADIUS),
                glam::Quat::IDENTITY,
                p,
            ),
            colour: [rgb[0], rgb[1], rgb[2], 1.0],
            unlit: true,
            casts_shadow: false,
        })
        .collect();
    Scene {
        objects,
        floor: None,
        background: [0.0; 3],
        screen_from_world: Affine3A::IDENTITY,
        key_light: KEY_LIGHT,
        shadow_opacity: 0.0,
    }
}

impl Scene {
    /// Matrix flattening world points onto the floor (z = `lift`) along the key light.
    pub fn shadow_matrix(&self, lift: f32) -> Mat4 {
        let to_world = self.screen_from_world.inverse();
        let l = to_world.transform_vector3(self.key_light).normalize();
        let l = if l.z.abs() < 0.05 { Vec3::Z } else { l };
        // p' = p − l·(p.z / l.z), then z = lift.
        Mat4::from_cols(
            glam::Vec4::new(1.0, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, 1.0, 0.0, 0.0),
            glam::Vec4::new(-l.x / l.z, -l.y / l.z, 0.0, 0.0),
            glam::Vec4::new(0.0, 0.0, lift, 1.0),
        )
    }

    /// Screen-frame sample points of what is drawn, for the parallax budget: each object's
    /// origin pushed `model_radius` forward and back, and a grid over the floor.
    pub fn sample_points(&self, model_radius: f32) -> Vec<Vec3> {
        let mut pts: Vec<Vec3> = Vec::new();
        for o in &self.objects {
            let c = self
                .screen_from_world
                .transform_point3(Vec3::from(o.transform.translation));
            pts.push(c - Vec3::Z * model_radius);
            pts.push(c + Vec3::Z * model_radius);
        }
        if let Some(f) = self.floor {
            let n = 24;
            for i in 0..=n {
                for j in 0..=n {
                    let u = Vec2::new(i as f32, j as f32) / n as f32 * 2.0 - 1.0;
                    let w = (f.centre + u * f.half_size).extend(0.0);
                    pts.push(self.screen_from_world.transform_point3(w));
                }
            }
        }
        pts
    }

    /// The parallax range of this scene on a rig.
    pub fn parallax(&self, rig: &StereoRig) -> crate::stereo::ParallaxReport {
        // Only what the audience can see counts: points inside the centre view.
        let cam = rig.camera(crate::stereo::Eye::Centre);
        let visible = self.sample_points(0.15).into_iter().filter(|&p| {
            cam.project_ndc(p)
                .is_some_and(|q| q.x.abs() <= 1.0 && q.y.abs() <= 1.0)
        });
        rig.parallax_budget(visible)
    }
}

/// Colours of the balance overlay (linear RGB): centre of mass, ZMP, support polygon.
pub const OVERLAY_COM: [f32; 3] = [0.1, 0.9, 0.2];
pub const OVERLAY_ZMP: [f32; 3] = [1.0, 0.05, 0.05];
pub const OVERLAY_SUPPORT: [f32; 3] = [1.0, 0.8, 0.1];

/// Marks for balance: the centre of mass as a small ball with a plumb line to a disc on
/// the floor, the ZMP as a disc with a short post (the floor is seen at a grazing angle
/// from the seats, so flat marks alone vanish), and the support polygon's edges (world
/// points on z = 0). Unlit, lifted a few millimetres above the floor, casting no shadow.
pub fn balance_overlay(sphere: MeshId, com: Vec3, zmp: Vec3, polygon: &[Vec2]) -> Vec<SceneObject> {
    let mark = |rgb: [f32; 3], transform: Affine3A| SceneObject {
        mesh: sphere,
        transform,
        colour: [rgb[0], rgb[1], rgb[2], 1.0],
        unlit: true,
        casts_shadow: false,
    };
    let disc = |rgb, p: Vec3, r: f32, lift: f32| {
        mark(
            rgb,
            Affine3A::from_scale_rotation_translation(
                Vec3::new(r, r, 0.002),
                glam::Quat::IDENTITY,
                Vec3::new(p.x, p.y, lift),
            ),
        )
    };
    let mut out = Vec::new();
    let n = polygon.len();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let d = b - a;
        if n < 2 || d.length() < 1e-5 {
            continue;
        }
        let mid = (a + b) * 0.5;
        out.push(mark(
            OVERLAY_SUPPORT,
            Affine3A::from_scale_rotation_translation(
                Vec3::new(d.length() * 0.5, 0.01, 0.002),
                glam::Quat::from_rotation_z(crate::humanoid::heading::of_direction(d.extend(0.0))),
                Vec3::new(mid.x, mid.y, 0.003),
            ),
        ));
    }
    let post = |rgb, p: Vec3, r: f32, top: f32| {
        mark(
            rgb,
            Affine3A::from_scale_rotation_translation(
                Vec3::new(r, r, 0.5 * top),
                glam::Quat::IDENTITY,
                Vec3::new(p.x, p.y, 0.5 * top),
            ),
        )
    };
    out.push(disc(OVERLAY_COM, com, 0.04, 0.004));
    out.push(post(OVERLAY_COM, com, 0.006, com.z.max(0.01)));
    out.push(mark(
        OVERLAY_COM,
        Affine3A::from_scale_rotation_translation(Vec3::splat(0.025), glam::Quat::IDENTITY, com),
    ));
    out.push(disc(OVERLAY_ZMP, zmp, 0.04, 0.005));
    out.push(post(OVERLAY_ZMP, zmp, 0.012, 0.15));
    out
}
