//! The humanoid as odori uses it, read from the glTF file so that the program and every
//! other tool see the same body: links in parent-before-child order, the joint table,
//! masses, and the link meshes the renderer draws.

use super::design;
use super::error::HumanoidError;
use super::geometry::TriMesh;
use super::gltf_gen::{BIN_NAME, EXTRAS_VERSION, ZUP_NODE};
use glam::{Affine3A, Quat, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A revolute joint: the link it moves turns about `axis` (parent frame) by the angle.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    /// Index in every angle vector (SPEC §4 order).
    pub index: usize,
    pub axis: Vec3,
    pub lower: f32,
    pub upper: f32,
    /// The link this joint moves.
    pub link: usize,
}

/// A rigid link. `links[0]` is the free-floating waist.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    pub parent: Option<usize>,
    /// Joint position in the parent link's frame at rest (for the waist: its rest pose).
    pub offset: Vec3,
    /// The joint that moves this link (none for the waist).
    pub joint: Option<usize>,
    pub mass: f32,
    pub com: Vec3,
    /// Diagonal inertia about the centre of mass, link axes.
    pub inertia: Vec3,
    /// Index into [`Model::meshes`].
    pub mesh: Option<usize>,
}

/// A point the analysis stage tracks, fixed in a link.
#[derive(Debug, Clone, PartialEq)]
pub struct EndEffector {
    pub name: String,
    pub link: usize,
    pub point: Vec3,
}

/// A link mesh with its material's base colour (linear RGBA).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkMesh {
    pub name: String,
    pub mesh: TriMesh,
    pub colour: [f32; 4],
}

/// The loaded humanoid.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub meshes: Vec<LinkMesh>,
    pub end_effectors: Vec<EndEffector>,
    pub height: f32,
    pub source: PathBuf,
}

#[derive(Deserialize)]
struct LinkExtras {
    mass: f32,
    com: [f32; 3],
    inertia: [f32; 3],
}

#[derive(Deserialize)]
struct JointExtras {
    index: usize,
    axis: [f32; 3],
    lower: f32,
    upper: f32,
}

#[derive(Deserialize)]
struct NodeExtras {
    odori_link: Option<LinkExtras>,
    odori_joint: Option<JointExtras>,
}

#[derive(Deserialize)]
struct EeExtras {
    link: String,
    point: [f32; 3],
}

#[derive(Deserialize)]
struct ModelExtras {
    extras_version: u32,
    height: f32,
    end_effectors: std::collections::BTreeMap<String, EeExtras>,
}

#[derive(Deserialize)]
struct SceneExtras {
    odori_model: ModelExtras,
}

static BUILTIN_GLTF: &[u8] = include_bytes!("../../models/humanoid31.gltf");
static BUILTIN_BIN: &[u8] = include_bytes!("../../models/humanoid31.bin");

/// The shipped model's files as they are in `models/`: (`.gltf` JSON, `.bin`).
pub fn builtin_files() -> (&'static [u8], &'static [u8]) {
    (BUILTIN_GLTF, BUILTIN_BIN)
}

impl Model {
    /// The model shipped in `models/`, compiled into the binary.
    pub fn builtin() -> Result<Model, HumanoidError> {
        Self::from_gltf(
            BUILTIN_GLTF,
            BUILTIN_BIN,
            Path::new("models/humanoid31.gltf"),
        )
    }

    /// Loads a `.gltf` with its `.bin` next to it.
    pub fn load(path: &Path) -> Result<Model, HumanoidError> {
        let io = |file: &Path| {
            let file = file.to_path_buf();
            move |source| HumanoidError::Io { file, source }
        };
        let json = std::fs::read(path).map_err(io(path))?;
        let bin_path = path.with_file_name(BIN_NAME);
        let bin = std::fs::read(&bin_path).map_err(io(&bin_path))?;
        Self::from_gltf(&json, &bin, path)
    }

    /// Builds the model from the glTF JSON and its binary buffer. `file` names the source
    /// in error messages.
    pub fn from_gltf(json: &[u8], bin: &[u8], file: &Path) -> Result<Model, HumanoidError> {
        let err = |node: &str, what: String| HumanoidError::Model {
            file: file.to_path_buf(),
            node: node.to_string(),
            what,
        };
        let gltf = gltf::Gltf::from_slice(json).map_err(|source| HumanoidError::Gltf {
            file: file.to_path_buf(),
            source,
        })?;
        let doc = &gltf.document;
        let scene = doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| err("-", "the file has no scene".into()))?;
        let extras: SceneExtras = parse_extras(scene.extras(), "scene")
            .map_err(|w| err("scene", w))?
            .ok_or_else(|| {
                err(
                    "scene",
                    "no odori_model extras: not an odori humanoid".into(),
                )
            })?;
        let mx = extras.odori_model;
        if mx.extras_version != EXTRAS_VERSION {
            return Err(err(
                "scene",
                format!(
                    "extras version {} (this odori reads {EXTRAS_VERSION})",
                    mx.extras_version
                ),
            ));
        }
        let wrapper = scene
            .nodes()
            .find(|n| n.name() == Some(ZUP_NODE))
            .ok_or_else(|| err(ZUP_NODE, "missing".into()))?;
        let root = wrapper
            .children()
            .find(|n| n.name() == Some(design::ROOT))
            .ok_or_else(|| err(design::ROOT, "missing under the Z-up node".into()))?;

        let mut model = Model {
            links: Vec::new(),
            joints: Vec::new(),
            meshes: Vec::new(),
            end_effectors: Vec::new(),
            height: mx.height,
            source: file.to_path_buf(),
        };
        // Depth-first, so every parent precedes its children.
        let mut stack = vec![(root, None::<usize>)];
        while let Some((node, parent)) = stack.pop() {
            let name = node.name().unwrap_or("").to_string();
            let ex: NodeExtras = parse_extras(node.extras(), &name)
                .map_err(|w| err(&name, w))?
                .ok_or_else(|| err(&name, "no odori extras".into()))?;
            let lx = ex
                .odori_link
                .ok_or_else(|| err(&name, "no odori_link".into()))?;
            let (t, r, s) = node.transform().decomposed();
            if Quat::from_array(r).angle_between(Quat::IDENTITY) > 1e-6 || s != [1.0; 3] {
                return Err(err(
                    &name,
                    "links must have no rest rotation or scale".into(),
                ));
            }
            let index = model.links.len();
            let joint = match (parent, ex.odori_joint) {
                (None, _) => None,
                (Some(_), None) => return Err(err(&name, "a child link without a joint".into())),
                (Some(_), Some(j)) => {
                    let axis = Vec3::from(j.axis);
                    if (axis.length() - 1.0).abs() > 1e-4 || j.lower > j.upper {
                        return Err(err(&name, format!("bad joint axis {axis} or limits")));
                    }
                    model.joints.push(Joint {
                        name: name.clone(),
                        index: j.index,
                        axis,
                        lower: j.lower,
                        upper: j.upper,
                        link: index,
                    });
                    Some(model.joints.len() - 1)
                }
            };
            let mesh = match node.mesh() {
                None => None,
                Some(m) => {
                    model
                        .meshes
                        .push(read_mesh(&m, bin).map_err(|w| err(&name, w))?);
                    Some(model.meshes.len() - 1)
                }
            };
            model.links.push(Link {
                name,
                parent,
                offset: Vec3::from(t),
                joint,
                mass: lx.mass,
                com: Vec3::from(lx.com),
                inertia: Vec3::from(lx.inertia),
                mesh,
            });
            let mut kids: Vec<_> = node.children().collect();
            kids.reverse();
            stack.extend(kids.into_iter().map(|k| (k, Some(index))));
        }
        // Joints by their declared index, which must be exactly 0..DOF.
        model.joints.sort_by_key(|j| j.index);
        let ok = model.joints.len() == super::DOF
            && model.joints.iter().enumerate().all(|(i, j)| j.index == i);
        if !ok {
            return Err(err(
                "-",
                format!(
                    "expected joints numbered 0..{} once each, found {}",
                    super::DOF,
                    model.joints.len()
                ),
            ));
        }
        for (i, j) in model.joints.iter().enumerate() {
            model.links[j.link].joint = Some(i);
        }
        for (name, e) in mx.end_effectors {
            let link = model
                .link_index(&e.link)
                .map_err(|_| err("scene", format!("end effector {name} on unknown link")))?;
            model.end_effectors.push(EndEffector {
                name,
                link,
                point: Vec3::from(e.point),
            });
        }
        Ok(model)
    }

    /// Number of joint angles a pose carries.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Total mass in kilograms.
    pub fn mass(&self) -> f32 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Result<usize, HumanoidError> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| HumanoidError::UnknownName {
                name: name.into(),
                known: self
                    .joints
                    .iter()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// An end effector by name (`left_hand`, `right_hand`, `left_foot`, `right_foot`).
    pub fn end_effector(&self, name: &str) -> Result<&EndEffector, HumanoidError> {
        self.end_effectors
            .iter()
            .find(|e| e.name == name)
            .ok_or_else(|| HumanoidError::UnknownName {
                name: name.into(),
                known: self
                    .end_effectors
                    .iter()
                    .map(|e| e.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Index of a link by name.
    pub fn link_index(&self, name: &str) -> Result<usize, HumanoidError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| HumanoidError::UnknownName {
                name: name.into(),
                known: self
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Checks that `angles` has one finite value per joint, each within its limits.
    pub fn check_angles(&self, angles: &[f32]) -> Result<(), HumanoidError> {
        self.check_count(angles)?;
        for (j, &a) in self.joints.iter().zip(angles) {
            if !a.is_finite() {
                return Err(HumanoidError::NotFinite {
                    joint: j.name.clone(),
                    value: a,
                });
            }
            if a < j.lower || a > j.upper {
                return Err(HumanoidError::OutOfLimit {
                    joint: j.name.clone(),
                    value: a,
                    min: j.lower,
                    max: j.upper,
                });
            }
        }
        Ok(())
    }

    /// Clamps every angle into its joint's limits and returns how many were changed.
    /// Non-finite angles are an error: there is no sensible value to clamp them to.
    pub fn clamp_angles(&self, angles: &mut [f32]) -> Result<usize, HumanoidError> {
        self.check_count(angles)?;
        let mut changed = 0;
        for (j, a) in self.joints.iter().zip(angles.iter_mut()) {
            if !a.is_finite() {
                return Err(HumanoidError::NotFinite {
                    joint: j.name.clone(),
                    value: *a,
                });
            }
            let c = a.clamp(j.lower, j.upper);
            if c != *a {
                *a = c;
                changed += 1;
            }
        }
        Ok(changed)
    }

    pub(crate) fn check_count(&self, angles: &[f32]) -> Result<(), HumanoidError> {
        if angles.len() != self.dof() {
            return Err(HumanoidError::AngleCount {
                expected: self.dof(),
                found: angles.len(),
            });
        }
        Ok(())
    }

    /// The rest pose of the waist (standing, feet on the floor).
    pub fn rest_root(&self) -> Affine3A {
        Affine3A::from_translation(self.links[0].offset)
    }
}

fn parse_extras<T: for<'de> Deserialize<'de>>(
    extras: &gltf::json::Extras,
    what: &str,
) -> Result<Option<T>, String> {
    match extras {
        None => Ok(None),
        Some(raw) => serde_json::from_str(raw.get())
            .map(Some)
            .map_err(|e| format!("bad extras on {what}: {e}")),
    }
}

fn read_mesh(m: &gltf::Mesh<'_>, bin: &[u8]) -> Result<LinkMesh, String> {
    let mut out = TriMesh::default();
    let mut colour = [1.0; 4];
    for prim in m.primitives() {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err("only triangle meshes are supported".into());
        }
        colour = prim.material().pbr_metallic_roughness().base_color_factor();
        let reader = prim.reader(|b| (b.index() == 0).then_some(bin));
        let pos: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or("mesh without POSITION")?
            .collect();
        let nor: Vec<[f32; 3]> = reader
            .read_normals()
            .ok_or("mesh without NORMAL")?
            .collect();
        if pos.len() != nor.len() {
            return Err("POSITION and NORMAL counts differ".into());
        }
        let idx: Vec<u32> = reader
            .read_indices()
            .ok_or("mesh without indices")?
            .into_u32()
            .collect();
        if idx.iter().any(|&i| i as usize >= pos.len()) {
            return Err("index out of range".into());
        }
        let part = TriMesh {
            positions: pos,
            normals: nor,
            indices: idx.into_iter().map(|i| i as u16).collect(),
        };
        if out.positions.len() + part.positions.len() > u16::MAX as usize {
            return Err("mesh too large for 16-bit indices".into());
        }
        out.append(&part);
    }
    Ok(LinkMesh {
        name: m.name().unwrap_or("").to_string(),
        mesh: out,
        colour,
    })
}
