//! Exponential back-off for reconnecting (a serial link, a camera stream, the retrieval's link
//! supervision). Pure: time is the caller's.

/// Exponential back-off between reconnect attempts: `initial`, doubling up to `max`, reset on
/// success. Time is the caller's (seconds since an arbitrary origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backoff {
    /// First delay, seconds.
    pub initial_s: f64,
    /// Longest delay, seconds.
    pub max_s: f64,
    delay_s: f64,
    next_at_s: f64,
    /// Failed attempts since the last success.
    pub failures: u32,
}

impl Backoff {
    /// A back-off starting at `initial_s`, capped at `max_s`.
    pub fn new(initial_s: f64, max_s: f64) -> Self {
        Self {
            initial_s,
            max_s,
            delay_s: initial_s,
            next_at_s: 0.0,
            failures: 0,
        }
    }

    /// Whether an attempt is due at `now_s`.
    pub fn due(&self, now_s: f64) -> bool {
        now_s >= self.next_at_s
    }

    /// Record a failed attempt at `now_s`; returns the delay until the next one.
    pub fn failed(&mut self, now_s: f64) -> f64 {
        let d = self.delay_s;
        self.next_at_s = now_s + d;
        self.delay_s = (self.delay_s * 2.0).min(self.max_s);
        self.failures += 1;
        d
    }

    /// Record success: the next failure starts from the initial delay again.
    pub fn succeeded(&mut self) {
        self.delay_s = self.initial_s;
        self.next_at_s = 0.0;
        self.failures = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_and_resets() {
        let mut b = Backoff::new(0.25, 2.0);
        assert!(b.due(0.0));
        assert_eq!(b.failed(0.0), 0.25);
        assert!(!b.due(0.2) && b.due(0.25));
        assert_eq!(b.failed(0.25), 0.5);
        assert_eq!(b.failed(0.75), 1.0);
        assert_eq!(b.failed(1.75), 2.0);
        assert_eq!(b.failed(3.75), 2.0, "capped");
        b.succeeded();
        assert_eq!(b.failed(10.0), 0.25);
    }
}
