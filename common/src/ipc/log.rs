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

/// A `fmt::Write` into a fixed buffer that keeps what fits (whole characters, newlines as
/// spaces, room left for the `...` and newline the line may end with) and notes that the rest
/// was cut.
struct Line {
    bytes: [u8; MAX_LINE],
    len: usize,
    cut: bool,
}

impl Line {
    fn new() -> Self {
        Line {
            bytes: [0; MAX_LINE],
            len: 0,
            cut: false,
        }
    }

    /// What was written: whole UTF-8 characters only, so always valid.
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or_default()
    }

    /// Appends `s` whole if it fits in the full buffer (for the line's end).
    fn push_end(&mut self, s: &str) {
        if self.len + s.len() <= MAX_LINE {
            self.bytes[self.len..self.len + s.len()].copy_from_slice(s.as_bytes());
            self.len += s.len();
        }
    }

    /// Drops trailing whitespace.
    fn trim_end(&mut self) {
        self.len = self.as_str().trim_end().len();
    }
}

impl std::fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        if self.cut {
            return Ok(());
        }
        for c in s.chars() {
            let c = if c == '\n' { ' ' } else { c };
            let n = c.len_utf8();
            if self.len + n > MAX_LINE - 4 {
                self.cut = true;
                return Ok(());
            }
            c.encode_utf8(&mut self.bytes[self.len..self.len + n]);
            self.len += n;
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

/// Formats one log line: `iceoryx2 warning (Sender): message`, cut at [`MAX_LINE`]; `name` is
/// the origin's type name ([`origin_name`]).
fn format_line(level: LogLevel, name: &str, message: std::fmt::Arguments, suppressed: u64) -> Line {
    let mut line = Line::new();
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
    line.trim_end();
    if suppressed > 0 {
        let _ = write!(line, " ({suppressed} more left out since the last line)");
    }
    line
}

/// Whether a message is one tdroute expects and leaves out: iceoryx2's warning that no config
/// file was found. tdroute configures iceoryx2 with its defaults on purpose (`node.rs`), and
/// iceoryx2 still looks for a file when it cleans up after a dead process, which every demo
/// and test that stops a client does; the warning then says nothing the user can act on.
fn expected(level: LogLevel, origin: &str, message: &std::fmt::Arguments) -> bool {
    level == LogLevel::Warn
        && origin == "Config::global_config"
        && message
            .as_str()
            .is_some_and(|m| m.starts_with("No config file was loaded"))
}

impl Log for Concise {
    fn log(&self, level: LogLevel, origin: std::fmt::Arguments, message: std::fmt::Arguments) {
        let mut origin_text = Line::new();
        let _ = write!(origin_text, "{origin}");
        let name = origin_name(origin_text.as_str());
        if expected(level, name, &message) {
            return;
        }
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
        let mut line = format_line(level, name, message, suppressed);
        line.push_end(if line.cut { "...\n" } else { "\n" });
        let _ = std::io::stderr().write_all(line.as_str().as_bytes());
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
        // As `log` does: the origin formatted into a line buffer (cut), its type name taken.
        let mut origin = Line::new();
        let _ = write!(origin, "{dump}");
        assert!(origin.cut, "a 7 KB dump does not fit");
        let l = format_line(
            LogLevel::Warn,
            origin_name(origin.as_str()),
            format_args!("Unable to establish connection to new receiver 4753."),
            0,
        );
        assert_eq!(
            l.as_str(),
            "iceoryx2 warning (Sender): Unable to establish connection to new receiver 4753."
        );
        assert!(!l.cut);
        let long = "x".repeat(2 * MAX_LINE);
        let l = format_line(LogLevel::Error, "", format_args!("{long}\nnext"), 3);
        assert!(l.cut && l.len <= MAX_LINE - 4, "{}", l.len);
        assert!(l.as_str().starts_with("iceoryx2 error: xxx"));
        let l = format_line(LogLevel::Info, "N", format_args!("a\nb "), 2);
        assert_eq!(
            l.as_str(),
            "iceoryx2 info (N): a b (2 more left out since the last line)"
        );
    }

    #[test]
    fn only_the_missing_config_file_warning_is_left_out() {
        let o = "Config::global_config";
        let no_file = || {
            format_args!("No config file was loaded, a config with default values will be used.")
        };
        assert!(expected(LogLevel::Warn, o, &no_file()));
        assert!(
            !expected(LogLevel::Error, o, &no_file()),
            "errors always print"
        );
        assert!(!expected(LogLevel::Warn, "Sender", &no_file()));
        let other = format_args!("Config file found but a failure occurred while reading it.");
        assert!(!expected(LogLevel::Warn, o, &other));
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
