//! For p with d = f(p) > 0 no sampled point of the ball of radius d is inside, and
//! |f(p) − f(q)| ≤ L·|p − q| for the declared L.
//! The property lives in `octomarch::fuzzing::properties`, shared with `tests/fuzz_properties.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::properties::no_overestimate(data));
