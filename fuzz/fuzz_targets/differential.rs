//! Random scenes: the fast path against the f64 reference, at most 0.1 % hit mismatch on the
//! pixels the reference resolves. libFuzzer minimises a failing input (`cargo fuzz tmin`), and
//! `cargo run --example differential_scene` shows a seed's error picture.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| octomarch::fuzzing::differential::differential_property(data));
