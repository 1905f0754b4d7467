//! Who drives: several browsers watch one session, one at a time drives it.
//! A pointer-down (or a wheel turn or key) takes a free lease; the driver's
//! pointer-up or [`SILENCE`] without input from it frees it.

use std::time::{Duration, Instant};

/// How long a driver may stay silent before the lease is free again.
pub const SILENCE: Duration = Duration::from_secs(2);

/// The driver lease.
#[derive(Debug, Clone, Default)]
pub struct Lease {
    driver: Option<(u64, Instant)>,
}

impl Lease {
    /// The client that drives now, if any.
    pub fn driver(&self) -> Option<u64> {
        self.driver.map(|(c, _)| c)
    }

    /// `client` asks to drive at `now`: granted when the lease is free, its
    /// own, or its holder fell silent.
    pub fn take(&mut self, client: u64, now: Instant) -> bool {
        match self.driver {
            Some((c, last)) if c != client && now.saturating_duration_since(last) < SILENCE => {
                false
            }
            _ => {
                self.driver = Some((client, now));
                true
            }
        }
    }

    /// Input from `client` at `now`: true (and the silence timer restarts)
    /// when it drives.
    pub fn touch(&mut self, client: u64, now: Instant) -> bool {
        match &mut self.driver {
            Some((c, last)) if *c == client => {
                *last = now;
                true
            }
            _ => false,
        }
    }

    /// `client` lets go (pointer-up, disconnect); true when it drove.
    pub fn release(&mut self, client: u64) -> bool {
        if self.driver() == Some(client) {
            self.driver = None;
            true
        } else {
            false
        }
    }

    /// Frees the lease when its holder was silent for [`SILENCE`] at `now`;
    /// the client that lost it.
    pub fn expire(&mut self, now: Instant) -> Option<u64> {
        match self.driver {
            Some((c, last)) if now.saturating_duration_since(last) >= SILENCE => {
                self.driver = None;
                Some(c)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_drives_until_release_or_silence() {
        let t0 = Instant::now();
        let mut l = Lease::default();
        assert!(l.take(1, t0));
        assert!(!l.take(2, t0 + Duration::from_millis(500)), "held by 1");
        assert!(l.touch(1, t0 + Duration::from_millis(1500)));
        assert!(!l.touch(2, t0 + Duration::from_millis(1500)));
        assert_eq!(
            l.expire(t0 + Duration::from_millis(3000)),
            None,
            "1 spoke at 1.5 s"
        );
        assert_eq!(l.expire(t0 + Duration::from_millis(3600)), Some(1));
        assert!(l.take(2, t0 + Duration::from_millis(3700)));
        assert!(!l.release(1));
        assert!(l.release(2));
        assert_eq!(l.driver(), None);
    }

    #[test]
    fn a_silent_driver_loses_the_lease_to_the_next_pointer_down() {
        let t0 = Instant::now();
        let mut l = Lease::default();
        assert!(l.take(1, t0));
        assert!(l.take(2, t0 + SILENCE));
        assert_eq!(l.driver(), Some(2));
    }
}
