//! Arbitrary bytes as a scene script give a scene or a clean error within the script
//! limits: never a panic, a hang or unbounded memory.
//! The property lives in `octomarch::fuzzing::properties`, shared with `tests/fuzz_properties.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::properties::scene_script(data));
