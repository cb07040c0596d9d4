//! Passes built for a key the first time settings need them, and kept for as long as the
//! chain: settings can go back to earlier ones without building a pipeline, and a frame
//! still in flight never loses one it uses.

use crate::error::{Error, Result};

/// Values by key, built on first use and never dropped before the cache.
pub struct Cache<K, V> {
    entries: Vec<(K, V)>,
}

impl<K: PartialEq, V> Cache<K, V> {
    /// An empty cache.
    pub fn new() -> Self {
        Cache {
            entries: Vec::new(),
        }
    }

    /// The value of `key`, if built.
    pub fn get(&self, key: &K) -> Option<&V> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The value of `key`, or an internal error naming `what` when it was not built (the
    /// plan that records it built it first).
    pub fn built(&self, key: &K, what: &str) -> Result<&V> {
        self.get(key)
            .ok_or_else(|| Error::Invariant(format!("{what} the settings need was not built")))
    }

    /// Builds the value of `key` unless it is there.
    pub fn ensure(&mut self, key: K, build: impl FnOnce() -> Result<V>) -> Result<()> {
        if self.get(&key).is_none() {
            let value = build()?;
            self.entries.push((key, value));
        }
        Ok(())
    }

    /// The value of `key`, mutably, if built.
    pub fn get_mut(&mut self, key: &K) -> Option<&mut V> {
        self.entries
            .iter_mut()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_built_once_per_key() {
        let mut cache = Cache::new();
        let mut builds = 0;
        for key in [1, 2, 1, 2, 1] {
            cache
                .ensure(key, || {
                    builds += 1;
                    Ok(key * 10)
                })
                .unwrap();
        }
        assert_eq!(builds, 2);
        assert_eq!(cache.get(&2), Some(&20));
        assert!(cache.built(&3, "a pass").is_err());
    }
}
