//! Live capture: a performer's suit or tracker drives the humanoid over the network, frame
//! by frame (SPEC §4, replay). Each protocol's datagrams are decoded at the edge into the
//! same body landmarks as a capture file (metres, odori's axes: x forward, y left, z up), so
//! the retargeting that follows is the offline one (`Retargeter`), and `odori stream` can
//! send any capture as such a stream for rehearsal and for the tests.
//!
//! Protocols: the Xsens MVN network streamer (UDP, big-endian `MXTP` datagrams, pose type 02
//! with 23 segments) and the VMC protocol over OSC (UDP, Unity humanoid bones, local
//! transforms, left-handed Y up) and OptiTrack Motive's NatNet (UDP, marker sets named by the
//! model definitions).
//! No GPU, no window.

pub mod mvn;
pub mod natnet;
pub mod receiver;
pub mod record;
pub mod send;
pub mod vmc;

pub use receiver::{LiveFeed, LiveStatus, Shown};

use crate::mocap::mapping::Landmark;
use glam::Vec3;
use std::collections::BTreeMap;
use std::net::SocketAddr;

/// Landmarks of one frame, metres, odori axes.
pub type Landmarks = BTreeMap<Landmark, Vec3>;

/// A decoded frame of a stream.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveFrame {
    /// The sender's own frame counter, where the protocol has one.
    pub seq: Option<u64>,
    /// The sender's timestamp, seconds (MVN time code, VMC `/VMC/Ext/T`).
    pub stream_time_s: Option<f64>,
    pub landmarks: Landmarks,
}

/// Every way live input can fail; datagrams that do not decode are counted, not errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LiveError {
    #[error("{url}: not a live stream address ({what}); expected mvn://HOST:PORT, vmc://HOST:PORT or natnet://SERVER[:DATA_PORT]")]
    Url { url: String, what: String },
    #[error("{what}: {source}")]
    Net {
        what: String,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Mapping(#[from] crate::mocap::MocapError),
    #[error(transparent)]
    Humanoid(#[from] crate::humanoid::HumanoidError),
    #[error("nothing to send: {frames} frames at {rate} frames/s")]
    NothingToSend { frames: usize, rate: f64 },
}

/// The protocols odori speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Protocol {
    /// Xsens MVN network streamer (UDP, default port 9763).
    Mvn,
    /// VMC protocol over OSC (UDP, default port 39539).
    Vmc,
    /// OptiTrack Motive NatNet (UDP data 1511, commands 1510, multicast 239.255.42.99).
    Natnet,
}

impl Protocol {
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Mvn => "mvn",
            Protocol::Vmc => "vmc",
            Protocol::Natnet => "natnet",
        }
    }

    pub fn default_port(self) -> u16 {
        match self {
            Protocol::Mvn => 9763,
            Protocol::Vmc => 39539,
            Protocol::Natnet => 1511,
        }
    }
}

/// `mvn://HOST:PORT`, `vmc://HOST:PORT`, `natnet://HOST`: the protocol and where to listen.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveUrl {
    pub protocol: Protocol,
    pub addr: SocketAddr,
    pub text: String,
}

impl std::fmt::Display for LiveUrl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::str::FromStr for LiveUrl {
    type Err = LiveError;
    fn from_str(s: &str) -> Result<LiveUrl, LiveError> {
        let bad = |what: &str| LiveError::Url {
            url: s.to_string(),
            what: what.to_string(),
        };
        let (scheme, rest) = s.split_once("://").ok_or_else(|| bad("no scheme"))?;
        let protocol = match scheme.to_ascii_lowercase().as_str() {
            "mvn" => Protocol::Mvn,
            "vmc" => Protocol::Vmc,
            "natnet" => Protocol::Natnet,
            other => return Err(bad(&format!("unknown protocol {other:?}"))),
        };
        let rest = rest.trim_end_matches('/');
        let with_port = if rest
            .rsplit_once(':')
            .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
        {
            rest.to_string()
        } else {
            format!("{rest}:{}", protocol.default_port())
        };
        let addr = std::net::ToSocketAddrs::to_socket_addrs(&with_port)
            .map_err(|e| bad(&format!("cannot resolve {with_port}: {e}")))?
            .next()
            .ok_or_else(|| bad("no address"))?;
        Ok(LiveUrl {
            protocol,
            addr,
            text: s.to_string(),
        })
    }
}

/// A protocol's decoder. It keeps what spans datagrams (VMC's messages of one frame).
#[derive(Debug)]
pub enum Decoder {
    Mvn,
    Vmc(vmc::Assembler),
    Natnet(natnet::State),
}

impl Decoder {
    pub fn new(p: Protocol) -> Result<Decoder, LiveError> {
        match p {
            Protocol::Mvn => Ok(Decoder::Mvn),
            Protocol::Vmc => Ok(Decoder::Vmc(vmc::Assembler::default())),
            Protocol::Natnet => Ok(Decoder::Natnet(natnet::State::default())),
        }
    }

    /// Decodes one datagram: `Ok(Some)` a complete frame, `Ok(None)` a part of one or a
    /// message without a pose, `Err` garbage (to be counted and ignored).
    pub fn datagram(&mut self, bytes: &[u8]) -> Result<Option<LiveFrame>, String> {
        match self {
            Decoder::Mvn => mvn::decode(bytes),
            Decoder::Vmc(a) => a.datagram(bytes),
            Decoder::Natnet(s) => s.datagram(bytes),
        }
    }
}

/// Encodes one frame of landmarks as the datagrams of `protocol`.
pub fn encode(
    protocol: Protocol,
    seq: u64,
    time_s: f64,
    landmarks: &Landmarks,
) -> Result<Vec<Vec<u8>>, LiveError> {
    match protocol {
        Protocol::Mvn => Ok(vec![mvn::encode(seq, time_s, landmarks)]),
        Protocol::Vmc => Ok(vec![vmc::encode(time_s, landmarks)]),
        // The model definitions first and twice a second at 60 Hz, as a client may join late.
        Protocol::Natnet => {
            let mut out = Vec::new();
            if seq.is_multiple_of(30) {
                out.push(natnet::encode_model_definitions());
            }
            out.push(natnet::encode_frame(seq, time_s, landmarks));
            Ok(out)
        }
    }
}
