use odori::humanoid::Model;
use odori::live::{self, Protocol};
use std::net::ToSocketAddrs;
use std::sync::atomic::AtomicBool;

#[derive(clap::Args, Debug)]
pub struct StreamArgs {
    #[command(flatten)]
    pub input: super::args::MotionIn,
    /// The live protocol to speak.
    #[arg(long, value_enum)]
    pub protocol: Protocol,
    /// Where to send: HOST:PORT (the port defaults to the protocol's).
    #[arg(long)]
    pub to: String,
    /// Frames per second sent (default: the capture's own rate).
    #[arg(long, allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Start again at the end, until interrupted.
    #[arg(long = "loop")]
    pub looping: bool,
}

pub fn run(a: StreamArgs) -> anyhow::Result<()> {
    if let Some(r) = a.rate {
        if !(r.is_finite() && r > 0.0 && r <= 2000.0) {
            anyhow::bail!("--rate {r}: must be between 0 and 2000 frames per second");
        }
    }
    let with_port = if a
        .to
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        a.to.clone()
    } else {
        format!("{}:{}", a.to, a.protocol.default_port())
    };
    let to = with_port
        .to_socket_addrs()
        .map_err(|e| anyhow::anyhow!("--to {}: {e}", a.to))?
        .next()
        .ok_or_else(|| anyhow::anyhow!("--to {}: no address", a.to))?;
    let model = Model::builtin()?;
    let loaded = a.input.load(&model)?;
    let (frames, source_rate) = live::send::landmark_frames(&model, &loaded)?;
    let rate = a.rate.unwrap_or(source_rate);
    eprintln!(
        "odori: streaming {} ({} frames at {source_rate:.2} frames/s) as {} to {to} at {rate:.2} frames/s{}",
        a.input.motion.display(),
        frames.len(),
        a.protocol.name(),
        if a.looping { ", looping" } else { "" }
    );
    let stop = AtomicBool::new(false);
    let report = live::send::send(a.protocol, to, &frames, source_rate, rate, a.looping, &stop)?;
    eprintln!(
        "odori: sent {} frames ({} datagrams) in {:.2} s",
        report.frames, report.datagrams, report.seconds
    );
    Ok(())
}
