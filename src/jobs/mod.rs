//! The durable job queue: the store (SQLite or PostgreSQL through sqlx), the records it keeps,
//! and the worker pool that runs processes on a bounded rayon pool.

pub mod keys;
pub mod record;
pub mod service;
pub mod store;
pub mod worker;

pub use record::{JobRecord, JobStatus};
pub use store::{Backend, ListFilter, Store, StoreError};
