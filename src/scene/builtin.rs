//! The built-in scenes: the article's six parts and the showcase, compiled into the binary.

/// Built-in scene names with a one-line description each.
pub const BUILTIN_SCENES: &[(&str, &str, &str)] = &[
    ("part1", "the article's Part 1: a flat red sphere", include_str!("../../scenes/part1.rhai")),
    ("part2", "Part 2: the sphere with Phong lighting from two lights", include_str!("../../scenes/part2.rhai")),
    ("part3", "Part 3: a cube seen from (8, 5, 7) with the look-at camera", include_str!("../../scenes/part3.rhai")),
    ("part4", "Part 4: CSG, the cube intersected with a sphere", include_str!("../../scenes/part4.rhai")),
    ("part5", "Part 5: as Part 4 with the cube bobbing", include_str!("../../scenes/part5.rhai")),
    ("part6", "Part 6: the article's header, a CSG nut with orbiting balls", include_str!("../../scenes/part6.rhai")),
    (
        "showcase",
        "primitives, smooth blends, domain operations, materials, shadows, AO",
        include_str!("../../scenes/showcase.rhai"),
    ),
];

/// The source of a built-in scene, by name.
pub fn builtin_source(name: &str) -> Option<&'static str> {
    BUILTIN_SCENES.iter().find(|(n, _, _)| *n == name).map(|(_, _, s)| *s)
}
