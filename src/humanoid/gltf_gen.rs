//! Writes the humanoid's glTF 2.0 file from the design table. This generator is how the
//! committed `models/humanoid31.gltf` + `.bin` were made (`odori model --out models`), and a
//! test regenerates them in memory and checks the committed files match byte for byte, so
//! the file and the table can never drift apart.
//!
//! glTF is Y-up with the asset facing +Z; odori is Z-up facing +X. A wrapper node
//! (`odori_zup`) carries the fixed rotation between the two so viewers show the humanoid
//! standing, while odori reads the link tree below it in its own frame.

use super::design::{self, LinkDesign, Shape, Side};
use super::geometry::{shape_inertia, shape_mesh, TriMesh};
use glam::{Mat3, Quat, Vec3};
use serde_json::{json, Value};

/// File name of the binary buffer next to the `.gltf`.
pub const BIN_NAME: &str = "humanoid31.bin";
/// File name of the model.
pub const GLTF_NAME: &str = "humanoid31.gltf";
/// Name of the wrapper node that turns odori's Z-up frame into glTF's Y-up frame.
pub const ZUP_NODE: &str = "odori_zup";
/// Version of the `extras` layout that [`super::Model`] reads.
pub const EXTRAS_VERSION: u32 = 1;

/// The rotation taking odori's frame (Z up, X forward) to glTF's (Y up, Z forward).
pub fn zup_to_gltf() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::Z, Vec3::X, Vec3::Y))
}

fn material(name: &str, rgb: [f32; 3]) -> Value {
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 0.6
        }
    })
}

/// Base colours of the four material classes (linear RGB).
pub fn side_colour(side: Side) -> [f32; 3] {
    match side {
        Side::Left => [0.10, 0.30, 0.85],
        Side::Right => [0.85, 0.22, 0.08],
        Side::Centre => [0.72, 0.72, 0.70],
        Side::Head => [0.80, 0.62, 0.50],
    }
}

fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
        Side::Centre => 2,
        Side::Head => 3,
    }
}

struct BinWriter {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl BinWriter {
    fn align(&mut self) {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
    }

    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        self.align();
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target
        }));
        self.views.len() - 1
    }

    fn vec3(&mut self, data: &[[f32; 3]], with_bounds: bool) -> usize {
        let view = self.view(bytemuck::cast_slice(data), 34962);
        let mut acc = json!({
            "bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC3"
        });
        if with_bounds {
            let m = TriMesh {
                positions: data.to_vec(),
                ..Default::default()
            };
            let (lo, hi) = m.bounds();
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u16]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), 34963);
        self.accessors.push(json!({
            "bufferView": view, "componentType": 5123, "count": data.len(), "type": "SCALAR"
        }));
        self.accessors.len() - 1
    }

    fn mesh(&mut self, name: &str, m: &TriMesh, material: usize) -> Value {
        let pos = self.vec3(&m.positions, true);
        let nor = self.vec3(&m.normals, false);
        let idx = self.indices(&m.indices);
        json!({
            "name": name,
            "primitives": [{
                "attributes": { "POSITION": pos, "NORMAL": nor },
                "indices": idx,
                "material": material,
                "mode": 4
            }]
        })
    }
}

fn link_extras(mass: f32, com: Vec3, shape: &Shape) -> Value {
    json!({ "mass": mass, "com": com.to_array(), "inertia": shape_inertia(shape, mass) })
}

/// Generates the model: the `.gltf` JSON text and the `.bin` buffer.
pub fn generate() -> (String, Vec<u8>) {
    let links = design::links();
    let mut w = BinWriter {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();

    // Node 0: the Z-up wrapper; node 1: the waist; nodes 2..33: the 31 joint links.
    let q = zup_to_gltf();
    nodes.push(json!({
        "name": ZUP_NODE, "rotation": [q.x, q.y, q.z, q.w], "children": [1]
    }));
    let waist_mesh = shape_mesh(&design::WAIST_SHAPE).expect("waist has a shape");
    meshes.push(w.mesh(design::ROOT, &waist_mesh, side_index(Side::Centre)));
    let mut waist = json!({
        "name": design::ROOT,
        "translation": [0.0, 0.0, design::WAIST_HEIGHT],
        "mesh": 0,
        "extras": { "odori_link": link_extras(design::WAIST_MASS, Vec3::ZERO, &design::WAIST_SHAPE) }
    });
    let node_of = |name: &str| -> usize {
        if name == design::ROOT {
            1
        } else {
            2 + links
                .iter()
                .position(|l| l.name == name)
                .expect("parent in table")
        }
    };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len() + 2];
    for (i, l) in links.iter().enumerate() {
        children[node_of(l.parent)].push(2 + i);
    }
    waist["children"] = json!(children[1]);
    nodes.push(waist);

    for (i, l) in links.iter().enumerate() {
        nodes.push(link_node(&mut w, &mut meshes, i, l, &children[2 + i]));
    }

    let ee: serde_json::Map<String, Value> = design::END_EFFECTORS
        .iter()
        .map(|(name, link, p)| {
            (
                name.to_string(),
                json!({ "link": link, "point": p.to_array() }),
            )
        })
        .collect();
    let materials = vec![
        material("left_limbs", side_colour(Side::Left)),
        material("right_limbs", side_colour(Side::Right)),
        material("trunk", side_colour(Side::Centre)),
        material("head", side_colour(Side::Head)),
    ];
    let doc = json!({
        "asset": { "version": "2.0", "generator": "odori model generator (src/humanoid/gltf_gen.rs)",
                   "copyright": "odori contributors, CC0-1.0" },
        "scene": 0,
        "scenes": [{
            "name": "humanoid31",
            "nodes": [0],
            "extras": { "odori_model": {
                "extras_version": EXTRAS_VERSION,
                "dof": links.len(),
                "height": design::HEIGHT,
                "mass": design::TOTAL_MASS,
                "frame": "odori: +Z up, +X forward, +Y left, metres, radians",
                "end_effectors": ee
            }}
        }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": w.accessors,
        "bufferViews": w.views,
        "buffers": [{ "uri": BIN_NAME, "byteLength": w.bin.len() }]
    });
    let mut text = serde_json::to_string_pretty(&doc).expect("json of plain values");
    text.push('\n');
    (text, w.bin)
}

fn link_node(
    w: &mut BinWriter,
    meshes: &mut Vec<Value>,
    index: usize,
    l: &LinkDesign,
    children: &[usize],
) -> Value {
    let mut node = json!({
        "name": l.name,
        "extras": {
            "odori_joint": {
                "index": index, "axis": l.axis.to_array(), "lower": l.lower, "upper": l.upper
            },
            "odori_link": link_extras(l.mass, l.com, &l.shape)
        }
    });
    if l.offset != Vec3::ZERO {
        node["translation"] = json!(l.offset.to_array());
    }
    if let Some(m) = shape_mesh(&l.shape) {
        meshes.push(w.mesh(l.name, &m, side_index(l.side)));
        node["mesh"] = json!(meshes.len() - 1);
    }
    if !children.is_empty() {
        node["children"] = json!(children);
    }
    node
}
