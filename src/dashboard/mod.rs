//! The dashboard's static assets, embedded in the binary.

/// The page served at `/` for browsers.
pub const INDEX_HTML: &str = include_str!("index.html");
