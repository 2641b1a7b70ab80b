//! The linear crate's integration tests, one module a file, in one test binary.

mod equivalent;
mod frf;
