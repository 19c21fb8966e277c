//! Waiting for a condition that another process makes true.

use std::time::{Duration, Instant};

/// Polls `f` every 20 ms until it returns `Some` or `timeout` passes (then `None`): for states
/// of another process that no event announces (a router has a snapshot, services are gone).
pub fn eventually<T>(timeout: Duration, mut f: impl FnMut() -> Option<T>) -> Option<T> {
    let until = Instant::now() + timeout;
    loop {
        if let Some(v) = f() {
            return Some(v);
        }
        if Instant::now() >= until {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_the_first_value_or_none_after_the_timeout() {
        let mut n = 0;
        assert_eq!(
            eventually(Duration::from_secs(5), || {
                n += 1;
                (n == 3).then_some(n)
            }),
            Some(3)
        );
        let t = Instant::now();
        assert_eq!(eventually(Duration::from_millis(50), || None::<()>), None);
        assert!(t.elapsed() >= Duration::from_millis(50));
    }
}
