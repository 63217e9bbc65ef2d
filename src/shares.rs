//! What clients hold: a budget of units held at once (bytes of uploads, bytes of answers,
//! connections), with a share of it per client, so that what one client holds, stalled or not,
//! leaves the rest to the others; who a client is; and the seat a connection holds in its
//! client's share of the connections, which moves to a key once a request on it names one. The
//! server (connections) and the API's middleware (uploads, answers, keys) both use it.

use std::collections::HashMap;
use std::fmt;
use std::hash::Hash;
use std::net::IpAddr;
use std::sync::{Arc, Mutex, PoisonError};

/// Who a request is, for its rate limit, its share of the uploads and its log line; in the
/// request's extensions once the access guard (`api::middleware::access::guard`) has passed it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Client {
    /// The name of the key it gave.
    Key(String),
    /// Its address, when the server has no keys.
    Address(IpAddr),
}

impl fmt::Display for Client {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Key(name) => write!(f, "key:{name}"),
            Self::Address(address) => write!(f, "address:{address}"),
        }
    }
}

/// The connection a request came on, held in its client's share of the connections: the server
/// puts it in the extensions of every request on the connection, under the connection's address;
/// the access guard (`api::middleware::access::guard`) moves it to the key a request gives (503 and the connection closed when that key
/// holds its share).
#[derive(Debug, Clone)]
pub struct Seat(pub Arc<Mutex<Hold<Client>>>);

/// Units held at once under a limit, and under a share of it per key (a client).
#[derive(Debug)]
pub struct Budget<K> {
    limit: usize,
    share: usize,
    held: Mutex<Held<K>>,
}

#[derive(Debug)]
struct Held<K> {
    total: usize,
    by_key: HashMap<K, usize>,
}

/// Why units were refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Over {
    /// The whole budget is held.
    Limit,
    /// The key holds its share.
    Share,
}

impl<K: Hash + Eq + Clone> Budget<K> {
    /// At most `limit` units at once, at most `share` of them by one key.
    pub fn new(limit: usize, share: usize) -> Arc<Self> {
        Arc::new(Self { limit, share, held: Mutex::new(Held { total: 0, by_key: HashMap::new() }) })
    }

    /// The whole budget.
    pub fn limit(&self) -> usize {
        self.limit
    }

    /// One key's share.
    pub fn share(&self) -> usize {
        self.share
    }

    /// Holds `units` for `key` until the hold is dropped, if they fit.
    pub fn take(self: &Arc<Self>, key: K, units: usize) -> Result<Hold<K>, Over> {
        let mut hold = Hold { budget: self.clone(), key, units: 0 };
        hold.grow(units)?;
        Ok(hold)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Held<K>> {
        self.held.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Units held for one key; released when dropped.
#[derive(Debug)]
pub struct Hold<K: Hash + Eq + Clone> {
    budget: Arc<Budget<K>>,
    key: K,
    units: usize,
}

impl<K: Hash + Eq + Clone> Hold<K> {
    /// Holds `more` units besides, if they fit.
    pub fn grow(&mut self, more: usize) -> Result<(), Over> {
        if more == 0 {
            return Ok(());
        }
        let budget = &self.budget;
        let mut held = budget.lock();
        let mine = held.by_key.get(&self.key).copied().unwrap_or(0);
        if mine.saturating_add(more) > budget.share {
            return Err(Over::Share);
        }
        if held.total.saturating_add(more) > budget.limit {
            return Err(Over::Limit);
        }
        held.total += more;
        *held.by_key.entry(self.key.clone()).or_insert(0) += more;
        self.units += more;
        Ok(())
    }

    /// The units held.
    pub fn units(&self) -> usize {
        self.units
    }

    /// Holds the same units for `key` instead, if they fit its share (the total is unchanged).
    pub fn transfer(&mut self, key: K) -> Result<(), Over> {
        if key == self.key {
            return Ok(());
        }
        let mut held = self.budget.lock();
        let theirs = held.by_key.get(&key).copied().unwrap_or(0);
        if theirs.saturating_add(self.units) > self.budget.share {
            return Err(Over::Share);
        }
        held.forget(&self.key, self.units);
        *held.by_key.entry(key.clone()).or_insert(0) += self.units;
        drop(held);
        self.key = key;
        Ok(())
    }
}

impl<K: Hash + Eq> Held<K> {
    /// Takes `units` off what `key` holds; forgets a key that holds nothing.
    fn forget(&mut self, key: &K, units: usize) {
        if let Some(mine) = self.by_key.get_mut(key) {
            *mine -= units;
            if *mine == 0 {
                self.by_key.remove(key);
            }
        }
    }
}

impl<K: Hash + Eq + Clone> Drop for Hold<K> {
    fn drop(&mut self) {
        if self.units == 0 {
            return;
        }
        let mut held = self.budget.lock();
        held.total -= self.units;
        held.forget(&self.key, self.units);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_holds_at_most_its_share_and_all_keys_at_most_the_limit() {
        let budget = Budget::new(10, 6);
        let mut a = budget.take("a", 4).expect("fits");
        assert_eq!(a.grow(3).unwrap_err(), Over::Share);
        let b = budget.take("b", 6).expect("fits");
        assert_eq!(budget.take("c", 1).unwrap_err(), Over::Limit);
        drop(b);
        a.grow(2).expect("fits again");
        assert_eq!(a.units(), 6);
        drop(a);
        assert!(budget.lock().by_key.is_empty(), "keys that hold nothing are forgotten");
        assert_eq!(budget.lock().total, 0);
    }

    #[test]
    fn a_hold_moves_to_another_key_within_its_share() {
        let budget = Budget::new(10, 2);
        let _b = budget.take("b", 2).expect("fits");
        let mut a = budget.take("a", 1).expect("fits");
        assert_eq!(a.transfer("b").unwrap_err(), Over::Share, "b holds its share");
        a.transfer("c").expect("c holds nothing");
        assert_eq!(budget.lock().by_key.get("c"), Some(&1));
        assert!(!budget.lock().by_key.contains_key("a"));
        assert_eq!(budget.lock().total, 3);
    }
}
