//! The library's integration tests: the conformance suite against Mesa's images,
//! the byte snapshot of polyshade's own output, the optics identities and the
//! seeded property loops. One test crate, so that the suite links once.

mod conformance;
mod differential;
mod optics;
mod properties;
mod snapshot;
