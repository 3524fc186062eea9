//! Integration tests of pintwin-rtde: codec, fuzzing, the backend against the virtual
//! controller, faults, and a third-party client's view of the virtual controller.

mod backend;
mod codec;
mod faults;
mod fuzz;
mod support;
mod third_party;
