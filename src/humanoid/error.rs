use std::path::PathBuf;

/// Everything that can go wrong loading the model or posing it. Each variant names what
/// was wrong and where (file, node, joint, value), so a message is enough to fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HumanoidError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: not a valid glTF 2.0 file: {source}")]
    Gltf {
        file: PathBuf,
        #[source]
        source: gltf::Error,
    },
    #[error("{file}: node {node:?}: {what}")]
    Model {
        file: PathBuf,
        node: String,
        what: String,
    },
    #[error("joint {joint:?}: angle {value} rad is outside its limits [{min}, {max}]")]
    OutOfLimit {
        joint: String,
        value: f32,
        min: f32,
        max: f32,
    },
    #[error("joint {joint:?}: angle {value} is not a finite number")]
    NotFinite { joint: String, value: f32 },
    #[error("root pose is not finite: {what}")]
    RootNotFinite { what: String },
    #[error("a pose needs {expected} joint angles, found {found}")]
    AngleCount { expected: usize, found: usize },
    #[error("no joint or link named {name:?} (known: {known})")]
    UnknownName { name: String, known: String },
}
