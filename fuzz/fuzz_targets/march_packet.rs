//! Arbitrary cameras and settings give finite steps and no NaN colour.
//! The property lives in `octomarch::fuzzing::properties`, shared with `tests/fuzz_properties.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::properties::march_packet(data));
