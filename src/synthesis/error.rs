use crate::humanoid::HumanoidError;
use thiserror::Error;

/// What can go wrong composing or balancing a dance.
#[derive(Debug, Error)]
pub enum SynthesisError {
    #[error("the sequence is empty: name at least one primitive (e.g. \"P0 P1\")")]
    EmptySequence,
    #[error("no primitive {name} in {library} (it has: {known})")]
    UnknownPrimitive {
        name: String,
        library: String,
        known: String,
    },
    #[error("{library} has no primitives to compose (its capture has no repeated movement)")]
    NoPrimitives { library: String },
    #[error("primitive {name} in {library}: {what}")]
    BadPrimitive {
        name: String,
        library: String,
        what: String,
    },
    #[error("--loop must be at least 1")]
    ZeroLoop,
    #[error("the motion has no frames")]
    EmptyMotion,
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
}
