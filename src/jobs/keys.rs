//! API keys: made here, stored as a public prefix and a hash (see the store), checked by the
//! HTTP layer.
//!
//! A key is `stk_` + 12 hex digits of prefix + `_` + 64 hex digits of secret, all from the
//! operating system's random source: 48 + 256 random bits. The database keeps the prefix (to
//! find the key, and to name it in logs and `keys list`) and the SHA-256 of the whole key. An
//! unkeyed hash suffices: the key has 256 bits of entropy, so nobody can search for a key by its
//! hash, and a stolen table yields nothing to present (no secret to rotate on the server side).

use serde::Serialize;
use sha2::{Digest, Sha256};

use super::record::now_ms;
use super::store::KeyRecord;

/// What a key may do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// GET its tenant's jobs and the catalogue.
    Read,
    /// And submit and dismiss its tenant's jobs.
    Submit,
    /// Everything, every tenant's jobs.
    Admin,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Read => "read",
            Self::Submit => "submit",
            Self::Admin => "admin",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        [Self::Read, Self::Submit, Self::Admin]
            .into_iter()
            .find(|r| r.as_str() == s)
    }
}

const MARK: &str = "stk_";
const PREFIX_HEX: usize = 12;
const SECRET_HEX: usize = 64;

fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut out = String::with_capacity(2 * bytes.len());
    for b in bytes {
        out.push(DIGITS[usize::from(b >> 4)] as char);
        out.push(DIGITS[usize::from(b & 15)] as char);
    }
    out
}

/// SHA-256 of `key`, hex.
pub fn hash(key: &str) -> String {
    hex(&Sha256::digest(key.as_bytes()))
}

/// The public prefix of a well-formed key (`stk_` and its 12 hex digits); `None` for anything
/// else, so a malformed key costs no database lookup.
pub fn prefix_of(key: &str) -> Option<&str> {
    let rest = key.strip_prefix(MARK)?;
    let (prefix, secret) = rest.split_once('_')?;
    let hexy = |s: &str, n: usize| s.len() == n && s.bytes().all(|b| b.is_ascii_hexdigit());
    (hexy(prefix, PREFIX_HEX) && hexy(secret, SECRET_HEX)).then(|| &key[..MARK.len() + PREFIX_HEX])
}

/// Whether `presented` hashes to `stored_hash`, in time independent of where they differ.
pub fn matches(presented: &str, stored_hash: &str) -> bool {
    let h = hash(presented);
    h.len() == stored_hash.len()
        && h.bytes()
            .zip(stored_hash.bytes())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
}

/// A new key: the plaintext (shown once) and its record.
pub fn generate(
    tenant: &str,
    role: Role,
    name: Option<String>,
    expires_days: Option<f64>,
) -> Result<(String, KeyRecord), getrandom::Error> {
    let mut bytes = [0u8; PREFIX_HEX / 2 + SECRET_HEX / 2];
    getrandom::fill(&mut bytes)?;
    let key = format!(
        "{MARK}{}_{}",
        hex(&bytes[..PREFIX_HEX / 2]),
        hex(&bytes[PREFIX_HEX / 2..])
    );
    let now = now_ms();
    let record = KeyRecord {
        prefix: key[..MARK.len() + PREFIX_HEX].to_string(),
        hash: hash(&key),
        tenant: tenant.to_string(),
        role: role.as_str().to_string(),
        name,
        created_ms: now,
        expires_ms: expires_days.map(|d| now + (d * 86_400_000.0) as i64),
        revoked_ms: None,
        last_used_ms: None,
    };
    Ok((key, record))
}

pub use crate::config::valid_tenant;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_random_well_formed_and_found_by_their_hash_only() {
        let (a, ra) = generate("t1", Role::Submit, None, None).unwrap();
        let (b, _) = generate("t1", Role::Submit, None, None).unwrap();
        assert_ne!(a, b);
        assert_eq!(a.len(), 4 + 12 + 1 + 64);
        assert_eq!(prefix_of(&a), Some(ra.prefix.as_str()));
        assert!(matches(&a, &ra.hash));
        assert!(!matches(&b, &ra.hash));
        assert!(!ra.hash.contains(&a[17..]));
        // SHA-256 of "abc" (FIPS 180-2's example).
        assert_eq!(
            hash("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        for bad in [
            "",
            "stk_",
            "stk_0123456789ab",
            &a[..a.len() - 1],
            &a.replace("stk_", "stx_"),
        ] {
            assert_eq!(prefix_of(bad), None, "{bad}");
        }
    }
}
