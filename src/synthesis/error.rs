use crate::humanoid::HumanoidError;
use thiserror::Error;

/// What can go wrong composing or balancing a dance.
#[derive(Debug, Error)]
#[non_exhaustive]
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
    #[error(
        "join {join} ({from} → {to}) has no foot on the floor at both ends: the left foot is \
         {:.3} m above it where {from} ends and {:.3} m where {to} begins, the right foot \
         {:.3} m and {:.3} m (a foot counts within 0.03 m); put a primitive that lands \
         between them",
        left.0, left.1, right.0, right.1
    )]
    NoSupport {
        join: usize,
        from: String,
        to: String,
        left: (f32, f32),
        right: (f32, f32),
    },
    #[error("the sequence must be played at least once")]
    ZeroLoop,
    #[error("the motion has no frames")]
    EmptyMotion,
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
}
