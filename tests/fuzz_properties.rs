//! The fuzz targets' properties under proptest: the same functions the `fuzz/` crate runs, fed
//! with deterministic pseudo-random bytes so `cargo test` checks them on every run. Inputs that
//! once violated a property are kept in `regressions` below.

use octomarch::fuzzing::properties as prop_fns;
use proptest::prelude::*;

fn bytes() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(any::<u8>(), 16..768)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn eval_finite(data in bytes()) { prop_fns::eval_finite(&data); }

    #[test]
    fn no_overestimate(data in bytes()) { prop_fns::no_overestimate(&data); }

    #[test]
    fn simd_matches_scalar(data in bytes()) { prop_fns::simd_matches_scalar(&data); }

    #[test]
    fn march_packet(data in bytes()) { prop_fns::march_packet(&data); }

    #[test]
    fn scene_script_bytes(data in bytes()) { prop_fns::scene_script(&data); }

    #[test]
    fn scene_script_mutated(cut in 0usize..400, junk in "[a-z0-9(){}.,;|&+*/ -]{0,12}") {
        // Valid scripts with a splice of junk: parse errors, type errors and runtime errors.
        let src = octomarch::builtin_source("part6").unwrap_or_default();
        let cut = cut.min(src.len());
        let cut = (0..=cut).rev().find(|&i| src.is_char_boundary(i)).unwrap_or(0);
        let mutated = format!("{}{}{}", &src[..cut], junk, &src[cut..]);
        prop_fns::scene_script(mutated.as_bytes());
    }
}

/// Inputs found by fuzzing or by hand that once broke a property stay here.
#[test]
fn regressions() {
    let cases: &[&[u8]] = &[
        b"",
        b"\x00\x00\x00\x00\x00\x00\x00\x00",
        &[0xff; 64],
        b"let a = sphere(1); for i in 0..30 { a = a | a; } a",
        b"fn f(x) { f(x + 1) } f(0)",
        b"loop { }",
        b"scene(sphere(1)).march(#{ max_steps: 0 })",
        // no_overestimate, found in its first minutes: a repetition of an intersection (a bound,
        // not a distance) jumps at cell walls; it now declares an infinite Lipschitz constant.
        &[
            102, 102, 102, 247, 247, 247, 102, 102, 102, 102, 102, 102, 102, 102, 4, 0, 87, 58, 0, 41, 114, 114, 114,
            114, 0, 0, 37, 37, 192, 4, 81, 30, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255,
            255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 0, 102, 102, 102,
            102, 110, 102, 102, 102, 102, 102, 102, 102, 102, 102, 102, 102, 46, 5, 148, 1, 0, 0, 0, 149, 149, 149,
            149, 149, 149, 149, 149, 149, 122, 255, 254,
        ],
        // scene_script: Rhai quoted a raw newline in its message ("Unexpected '\n'"); control
        // characters in error messages are escaped now.
        &[35, 35, 10, 246],
        // march_packet, after the lane hand-off went in: a lane handed back with no steps left took
        // one more than the cap; packets now hand off only while steps remain.
        &[
            24, 96, 8, 24, 96, 116, 116, 116, 116, 39, 116, 241, 116, 116, 116, 116, 116, 116, 14, 14, 42, 42, 37, 0,
            0, 0, 0, 8, 0, 0, 0, 0, 0, 0, 0, 0, 35, 40, 0, 0, 255, 0, 0,
        ],
    ];
    for c in cases {
        prop_fns::eval_finite(c);
        prop_fns::no_overestimate(c);
        prop_fns::simd_matches_scalar(c);
        prop_fns::scene_script(c);
        prop_fns::march_packet(c);
    }
}
