//! Which time-dependent semantics a query uses (docs/ROUTING.md): the engine runs it, the wire
//! carries it as a `u8` (`wire::request::mode`), the CLI parses it.

use std::fmt;
use std::str::FromStr;

/// How arcs are evaluated and which search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// Exact earliest arrival under speed-integration (FIFO) evaluation; label setting, TD-A*.
    #[default]
    Fifo,
    /// The paper's Algorithm 1 as written: step lookup at entry time, re-push on improvement.
    Paper,
    /// Conventional Dijkstra on the departure slot's weights; realized time driven under fifo.
    Static,
}

impl Mode {
    /// Every mode, in the order reports list them (the fifo optimum first, as the reference).
    pub const ALL: [Mode; 3] = [Mode::Fifo, Mode::Paper, Mode::Static];
    /// The mode's name as the command line and the JSON answers spell it (`fifo`, `paper`,
    /// `static`); `FromStr` reads the same names back.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Fifo => "fifo",
            Mode::Paper => "paper",
            Mode::Static => "static",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fifo" => Ok(Mode::Fifo),
            "paper" => Ok(Mode::Paper),
            "static" => Ok(Mode::Static),
            _ => Err(format!(
                "unknown mode '{s}', expected fifo, paper or static"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn round_trips_and_rejects() {
        for m in Mode::ALL {
            assert_eq!(m.to_string().parse::<Mode>(), Ok(m));
        }
        assert_eq!(Mode::default(), Mode::Fifo);
        assert!("FIFO".parse::<Mode>().unwrap_err().contains("expected"));
    }
}
