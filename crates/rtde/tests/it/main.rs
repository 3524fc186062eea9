//! Integration tests of pintwin-rtde: codec, fuzzing, the backend against the virtual
//! controller, faults, bad programs on the script port, and a third-party client's view of the
//! virtual controller.

// Helpers outside #[test] fns unwrap too; a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod backend;
mod bad_programs;
mod captured;
mod codec;
mod faults;
mod fuzz;
mod fuzz_clients;
mod lateness;
mod realtime;
mod sessions;
mod socket_fuzz;
mod support;
mod third_party;
