//! An arbitrary valid tree at arbitrary finite points gives finite distances and never panics;
//! invalid parameters are rejected when a node is built.
//! The property lives in `octomarch::fuzzing::properties`, shared with `tests/fuzz_properties.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::properties::eval_finite(data));
