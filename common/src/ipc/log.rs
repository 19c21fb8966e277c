//! iceoryx2's log lines, made fit for a terminal: one short line per message instead of the
//! `Debug` dump of the port that logged it (a single "Unable to establish connection to new
//! receiver" warning printed 30 KB: every segment state of the port), and a burst of the same
//! warning (each short-lived client that exits before the router's answer reaches it logs one)
//! folded into one line per second with a count of the lines left out.
//!
//! The logger formats into a fixed buffer on the stack and writes one line with one `write`
//! call, so it neither allocates (the router's steady state allocates nothing, and a warning
//! may come from its event loop) nor interleaves with other threads' lines.

use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::atomic::{AtomicU64, Ordering};

use iceoryx2_log::{Log, LogLevel};

/// Longest line printed (bytes, with the prefix); the rest of a message is cut with "...".
pub const MAX_LINE: usize = 400;

/// How far apart two printed warnings (or lower) are at least; errors are always printed.
const WARN_INTERVAL_NS: u64 = 1_000_000_000;

/// The logger [`install`] sets.
struct Concise {
    /// When a warning was last printed (CLOCK_MONOTONIC ns, 0 before).
    last_ns: AtomicU64,
    /// Warnings left out since the last printed one.
    suppressed: AtomicU64,
}

static CONCISE: Concise = Concise {
    last_ns: AtomicU64::new(0),
    suppressed: AtomicU64::new(0),
};

/// A `fmt::Write` into a fixed buffer that keeps what fits and notes that the rest was cut.
struct Line {
    buf: heapless::String<MAX_LINE>,
    cut: bool,
}

impl std::fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        if self.cut {
            return Ok(());
        }
        for c in s.chars() {
            // Room for the "...\n" the line may end with.
            let c = if c == '\n' { ' ' } else { c };
            if self.buf.len() + c.len_utf8() > MAX_LINE - 4 || self.buf.push(c).is_err() {
                self.cut = true;
                return Ok(());
            }
        }
        Ok(())
    }
}

/// The name of the type that logged, from its `Debug` text: what comes before the first
/// space, brace or parenthesis (`Sender { segment_states: ... }` -> `Sender`), without the
/// quotes of an origin given as a string.
fn origin_name(debug: &str) -> &str {
    let debug = debug.trim_start_matches('"');
    let end = debug.find([' ', '{', '(', '"']).unwrap_or(debug.len());
    &debug[..end]
}

/// Formats one log line: `iceoryx2 warning (Sender): message`, cut at [`MAX_LINE`].
fn format_line(
    level: LogLevel,
    origin: std::fmt::Arguments,
    message: std::fmt::Arguments,
    suppressed: u64,
) -> Line {
    let mut origin_text = Line {
        buf: heapless::String::new(),
        cut: false,
    };
    let _ = write!(origin_text, "{origin}");
    let name = origin_name(&origin_text.buf);
    let mut line = Line {
        buf: heapless::String::new(),
        cut: false,
    };
    let level = match level {
        LogLevel::Trace => "trace",
        LogLevel::Debug => "debug",
        LogLevel::Info => "info",
        LogLevel::Warn => "warning",
        LogLevel::Error => "error",
        LogLevel::Fatal => "fatal",
    };
    let _ = write!(line, "iceoryx2 {level}");
    if !name.is_empty() {
        let _ = write!(line, " ({name})");
    }
    let _ = write!(line, ": {message}");
    let text = line.buf.trim_end().len();
    line.buf.truncate(text);
    if suppressed > 0 {
        let _ = write!(line, " ({suppressed} more left out since the last line)");
    }
    line
}

impl Log for Concise {
    fn log(&self, level: LogLevel, origin: std::fmt::Arguments, message: std::fmt::Arguments) {
        let mut suppressed = 0;
        if level < LogLevel::Error {
            let now = crate::clock::now_ns();
            let last = self.last_ns.load(Ordering::Relaxed);
            if last != 0 && now.saturating_sub(last) < WARN_INTERVAL_NS {
                self.suppressed.fetch_add(1, Ordering::Relaxed);
                return;
            }
            self.last_ns.store(now, Ordering::Relaxed);
            suppressed = self.suppressed.swap(0, Ordering::Relaxed);
        }
        let mut line = format_line(level, origin, message, suppressed);
        let end = if line.cut { "...\n" } else { "\n" };
        let _ = line.buf.push_str(end);
        let _ = std::io::stderr().write_all(line.buf.as_bytes());
    }
}

/// Makes iceoryx2 log through the concise logger (once per process; later calls, or a call
/// after iceoryx2 has logged already, keep the logger it has).
pub fn install() {
    let _ = iceoryx2_log::set_logger(&CONCISE);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_port_dump_becomes_its_type_name_and_long_messages_are_cut() {
        let dump = format!(
            "Sender {{ segment_states: [{}] }}",
            "AtomicU64(0), ".repeat(500)
        );
        let l = format_line(
            LogLevel::Warn,
            format_args!("{dump}"),
            format_args!("Unable to establish connection to new receiver 4753."),
            0,
        );
        assert_eq!(
            l.buf.as_str(),
            "iceoryx2 warning (Sender): Unable to establish connection to new receiver 4753."
        );
        assert!(!l.cut);
        let long = "x".repeat(2 * MAX_LINE);
        let l = format_line(
            LogLevel::Error,
            format_args!(""),
            format_args!("{long}\nnext"),
            3,
        );
        assert!(l.cut && l.buf.len() <= MAX_LINE - 4, "{}", l.buf.len());
        assert!(l.buf.starts_with("iceoryx2 error: xxx"));
        let l = format_line(LogLevel::Info, format_args!("N"), format_args!("a\nb "), 2);
        assert_eq!(
            l.buf.as_str(),
            "iceoryx2 info (N): a b (2 more left out since the last line)"
        );
    }

    #[test]
    fn origin_names_stop_at_the_first_space_brace_or_parenthesis() {
        assert_eq!(origin_name("Sender { x: 1 }"), "Sender");
        assert_eq!(origin_name("Node(3)"), "Node");
        assert_eq!(origin_name("plain"), "plain");
        assert_eq!(
            origin_name("\"Config::global_config\""),
            "Config::global_config"
        );
        assert_eq!(origin_name(""), "");
    }
}
