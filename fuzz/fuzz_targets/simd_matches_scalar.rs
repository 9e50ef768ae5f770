//! The packet closure equals the scalar closure lane by lane; NaN/inf lanes never disturb
//! the other lanes.
//! The property lives in `octomarch::fuzzing::properties`, shared with `tests/fuzz_properties.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::properties::simd_matches_scalar(data));
