//! The `odori` command line: parse, call the library, print errors. Nothing here computes.

mod cli;

use clap::Parser;

/// Vulkan's loader opens libwayland, which prints "error: XDG_RUNTIME_DIR is invalid or
/// not set" (twice) when the variable is missing, as on a server, in CI or under sudo —
/// nothing failed, but a newcomer reads it as a failure. A private folder of our own
/// silences it; a variable that is set is left alone.
fn quiet_wayland() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("odori-runtime-{}", std::process::id()));
    let made = {
        use std::os::unix::fs::DirBuilderExt;
        std::fs::DirBuilder::new().mode(0o700).create(&dir).is_ok()
    };
    if made {
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

fn main() -> std::process::ExitCode {
    quiet_wayland();
    let args = cli::Cli::parse();
    let code = match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("odori: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    };
    if let Some(dir) = std::env::var_os("XDG_RUNTIME_DIR") {
        let dir = std::path::PathBuf::from(dir);
        if dir
            .file_name()
            .is_some_and(|n| n.to_string_lossy() == format!("odori-runtime-{}", std::process::id()))
        {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
    code
}
