use glam::{Affine3A, Mat3A, Vec3, Vec3A};

/// Where the stage (odori's world: Z up, the dancer facing +x) sits relative to the screen.
/// The stage point `centre` is put at depth `depth` in the screen frame (negative: behind
/// the screen, positive: in front) with the floor at height `floor_y`; the dancer faces the
/// audience (world +x → screen +z), so its left is the audience's right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StagePlacement {
    /// World point (on the floor) placed at the stage's reference position.
    pub centre: Vec3,
    /// Depth of that point in the screen frame, metres (negative is behind the screen).
    pub depth: f32,
    /// Height of the floor in the screen frame, metres.
    pub floor_y: f32,
    /// Turn of the stage about the vertical, radians (0: the dancer faces the audience).
    pub yaw: f32,
    /// World metres to screen metres (1: life size).
    pub scale: f32,
}

impl StagePlacement {
    /// Life size, 1.5 m behind the screen, the floor level with the screen's bottom edge.
    pub fn behind_screen(screen_height: f32) -> StagePlacement {
        StagePlacement {
            centre: Vec3::ZERO,
            depth: -1.5,
            floor_y: -0.5 * screen_height,
            yaw: 0.0,
            scale: 1.0,
        }
    }

    /// The rigid map from world coordinates to the screen frame.
    pub fn screen_from_world(&self) -> Affine3A {
        // World x (forward) → screen z, world y (left) → screen x, world z (up) → screen y.
        let axes = Mat3A::from_cols(Vec3A::Z, Vec3A::X, Vec3A::Y);
        let turn = Mat3A::from_rotation_z(self.yaw);
        let m = axes * turn * self.scale;
        let offset = Vec3A::new(0.0, self.floor_y, self.depth);
        Affine3A {
            matrix3: m,
            translation: offset - m * Vec3A::from(self.centre),
        }
    }
}
