//! Progress for long work. On a terminal it is indicatif's bar; where stderr is a file or a
//! pipe (a search of an hour run in batch, CI logs) indicatif would draw nothing, so the
//! same bar is written as a plain line now and then instead: a log that says how far the
//! work is and when it will end, without a line per step.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a progress line is written where stderr is not a terminal. Work shorter than
/// this writes none, so a quick command's output stays what it was.
const LINE_EVERY: Duration = Duration::from_secs(30);

/// The one progress bar style of the commands: `len` steps of `unit` (images, passes,
/// frames), hidden for a few steps where it would only flicker.
pub fn progress(len: u64, unit: &str) -> indicatif::ProgressBar {
    if len <= 3 {
        return indicatif::ProgressBar::hidden();
    }
    if std::io::stderr().is_terminal() {
        return styled(
            indicatif::ProgressBar::new(len),
            &format!("{{bar:40}} {{pos}}/{{len}} {unit}, {{per_sec}}, eta {{eta}}"),
        );
    }
    let lines = Lines::new(Box::new(std::io::stderr()), LINE_EVERY);
    logged(len, unit, lines)
}

/// A bar drawn as plain lines into `lines`.
fn logged(len: u64, unit: &str, lines: Lines) -> indicatif::ProgressBar {
    let target = indicatif::ProgressDrawTarget::term_like_with_hz(Box::new(lines), 1);
    styled(
        indicatif::ProgressBar::with_draw_target(Some(len), target),
        &format!("progress: {{pos}}/{{len}} {unit}, {{per_sec}}, eta {{eta}}"),
    )
}

fn styled(bar: indicatif::ProgressBar, template: &str) -> indicatif::ProgressBar {
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

/// A terminal for indicatif that keeps what a draw writes and passes it on as one line, at
/// most once every `every` (the first after `every` too).
struct Lines {
    out: Mutex<(Box<dyn Write + Send>, String, Instant)>,
    every: Duration,
}

impl Lines {
    fn new(out: Box<dyn Write + Send>, every: Duration) -> Lines {
        Lines {
            out: Mutex::new((out, String::new(), Instant::now())),
            every,
        }
    }
}

impl std::fmt::Debug for Lines {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lines").field("every", &self.every).finish()
    }
}

impl indicatif::TermLike for Lines {
    fn width(&self) -> u16 {
        200
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(s)
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        if let Ok(mut out) = self.out.lock() {
            out.1.push_str(s);
        }
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        if let Ok(mut out) = self.out.lock() {
            out.1.clear();
        }
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        let Ok(mut out) = self.out.lock() else {
            return Ok(());
        };
        let (writer, text, last) = &mut *out;
        let line = text.trim().to_string();
        text.clear();
        if line.is_empty() || last.elapsed() < self.every {
            return Ok(());
        }
        *last = Instant::now();
        writeln!(writer, "{line}")?;
        writer.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::{logged, Lines};
    use std::io::Write;
    use std::sync::{Arc, Mutex};
    use std::time::Duration;

    /// A writer the test reads back.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn run(every: Duration) -> String {
        let out = Shared::default();
        let bar = logged(50, "frames", Lines::new(Box::new(out.clone()), every));
        for _ in 0..50 {
            bar.inc(1);
            std::thread::sleep(Duration::from_millis(2));
        }
        bar.finish();
        let text = out.0.lock().unwrap().clone();
        String::from_utf8(text).unwrap()
    }

    #[test]
    fn away_from_a_terminal_the_bar_is_plain_lines_and_quick_work_writes_none() {
        let text = run(Duration::ZERO);
        let lines: Vec<&str> = text.lines().collect();
        assert!(!lines.is_empty(), "{text:?}");
        assert!(
            lines.iter().all(|l| l.starts_with("progress: ")),
            "{text:?}"
        );
        assert!(lines
            .iter()
            .all(|l| !l.contains('\r') && !l.contains('\u{1b}')));
        assert!(lines.last().unwrap().contains("50/50 frames"), "{text:?}");
        assert_eq!(run(Duration::from_secs(3600)), "");
    }
}
