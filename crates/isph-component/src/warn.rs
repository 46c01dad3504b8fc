//! Reporting a peer's faults once: the adapters meet the same bad command or failed
//! publish every coupling step, and a report per step would bury everything else.

/// Faults already reported, by key.
#[derive(Debug, Default, Clone)]
pub struct WarnOnce {
    seen: Vec<String>,
}

impl WarnOnce {
    /// Print `who: message (reported once)` to stderr the first time `key` comes;
    /// returns whether it printed. `message` is only built then.
    pub fn warn(&mut self, who: &str, key: &str, message: impl FnOnce() -> String) -> bool {
        if self.seen.iter().any(|k| k == key) {
            return false;
        }
        self.seen.push(key.to_string());
        eprintln!("{who}: {} (reported once)", message());
        true
    }

    /// The kind of a fault from its text: the text up to its first digit, so that a
    /// number in it (a norm, a step, a byte count) does not make every report new.
    pub fn kind(text: &str) -> String {
        text.chars().take_while(|c| !c.is_ascii_digit()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::WarnOnce;

    #[test]
    fn each_key_is_reported_once() {
        let mut w = WarnOnce::default();
        assert!(w.warn("test", "a", || "first".into()));
        assert!(!w.warn("test", "a", || unreachable!("not built twice")));
        assert!(w.warn("test", "b", || "second".into()));
        assert_eq!(WarnOnce::kind("norm 0.2 is off"), "norm ");
    }
}
