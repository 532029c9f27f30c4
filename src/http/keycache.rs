//! A node's memory of API keys: what it read of each (for [`KEY_CACHE`]), the per-key token
//! buckets of the rate limit, and when keys were used since the last write.

use std::collections::HashMap;
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::jobs::store::KeyRecord;
use crate::jobs::Store;

/// How long a node trusts what it read of a key: the bound on a revocation's reach.
pub const KEY_CACHE: Duration = Duration::from_secs(2);
/// Most cached lookups (found or not) before the cache is cleared.
const MAX_CACHED: usize = 100_000;

/// What a node read of a key (or that there is none) and when.
type Cached = (Option<Arc<KeyRecord>>, Instant);

struct Bucket {
    tokens: f64,
    at: Instant,
}

/// A node's authentication state.
#[derive(Default)]
pub struct Auth {
    cache: Mutex<HashMap<String, Cached>>,
    buckets: Mutex<HashMap<String, Bucket>>,
    used: Mutex<HashMap<String, i64>>,
    /// Failed authentications since start.
    pub failures: AtomicU64,
}

impl Auth {
    /// Notes that `prefix` was used at `now_ms` (to the second: one write of the map a second
    /// per key).
    pub(crate) fn note_use(&self, prefix: &str, now_ms: i64) {
        let mut used = self.used.lock().expect("used");
        match used.get_mut(prefix) {
            Some(t) if now_ms - *t < 1000 => {}
            Some(t) => *t = now_ms,
            None => {
                used.insert(prefix.to_string(), now_ms);
            }
        }
    }

    /// Takes what was used since the last call, for the store.
    pub fn take_used(&self) -> Vec<(String, i64)> {
        std::mem::take(&mut *self.used.lock().expect("used"))
            .into_iter()
            .collect()
    }

    /// One token of `prefix`'s bucket; `Err(seconds)` until the next when it is empty.
    pub(crate) fn take_token(&self, prefix: &str, rate: f64, burst: u32) -> Result<(), u64> {
        if rate.is_infinite() {
            return Ok(());
        }
        let now = Instant::now();
        let mut buckets = self.buckets.lock().expect("buckets");
        if buckets.len() > MAX_CACHED {
            buckets.clear();
        }
        if !buckets.contains_key(prefix) {
            buckets.insert(
                prefix.to_string(),
                Bucket {
                    tokens: f64::from(burst),
                    at: now,
                },
            );
        }
        let b = buckets.get_mut(prefix).expect("inserted");
        b.tokens = (b.tokens + now.duration_since(b.at).as_secs_f64() * rate).min(f64::from(burst));
        b.at = now;
        if b.tokens >= 1.0 {
            b.tokens -= 1.0;
            Ok(())
        } else {
            Err(((1.0 - b.tokens) / rate).ceil().max(1.0) as u64)
        }
    }

    /// The key of `prefix`, from the cache while it is fresh.
    pub(crate) async fn lookup(
        &self,
        store: &Store,
        prefix: &str,
    ) -> Result<Option<Arc<KeyRecord>>, crate::jobs::StoreError> {
        if let Some((rec, at)) = self.cache.lock().expect("cache").get(prefix) {
            if at.elapsed() < KEY_CACHE {
                return Ok(rec.clone());
            }
        }
        let rec = store.find_key(prefix).await?.map(Arc::new);
        let mut cache = self.cache.lock().expect("cache");
        if cache.len() > MAX_CACHED {
            cache.clear();
        }
        cache.insert(prefix.to_string(), (rec.clone(), Instant::now()));
        Ok(rec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bucket's arithmetic: `burst` at once, then one token per 1/rate s; the wait it names
    /// is the whole seconds until the next token; buckets are per key.
    #[test]
    fn the_token_bucket_refills_at_its_rate() {
        let auth = Auth::default();
        for _ in 0..4 {
            assert_eq!(auth.take_token("a", 0.5, 4), Ok(()));
        }
        // Empty: the next token in 2 s at 0.5/s.
        assert_eq!(auth.take_token("a", 0.5, 4), Err(2));
        assert_eq!(auth.take_token("b", 0.5, 4), Ok(()));
        assert_eq!(auth.take_token("c", f64::INFINITY, 1), Ok(()));
        assert_eq!(auth.take_token("c", f64::INFINITY, 1), Ok(()));
        // At 20/s a token every 50 ms: after 120 ms two, not three.
        for _ in 0..2 {
            assert_eq!(auth.take_token("d", 20.0, 2), Ok(()));
        }
        assert_eq!(auth.take_token("d", 20.0, 2), Err(1));
        std::thread::sleep(Duration::from_millis(120));
        assert_eq!(auth.take_token("d", 20.0, 2), Ok(()));
        assert_eq!(auth.take_token("d", 20.0, 2), Ok(()));
        assert_eq!(auth.take_token("d", 20.0, 2), Err(1));
    }

    /// "Last used" keeps one time per key, moved at most once a second, and is emptied when
    /// taken.
    #[test]
    fn last_use_is_kept_per_key_to_the_second() {
        let auth = Auth::default();
        auth.note_use("a", 10_000);
        auth.note_use("a", 10_500);
        auth.note_use("b", 10_200);
        let mut used = auth.take_used();
        used.sort();
        assert_eq!(
            used,
            vec![("a".to_string(), 10_000), ("b".to_string(), 10_200)]
        );
        assert!(auth.take_used().is_empty());
        auth.note_use("a", 10_000);
        auth.note_use("a", 11_000);
        assert_eq!(auth.take_used(), vec![("a".to_string(), 11_000)]);
    }
}
