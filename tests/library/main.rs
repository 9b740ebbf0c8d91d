//! The library's integration tests: the conformance suite against Mesa's images,
//! the optics identities and the seeded property loops. One test crate, so that the
//! suite links once.

mod conformance;
mod optics;
mod properties;
