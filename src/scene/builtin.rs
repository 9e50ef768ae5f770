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
    (
        "stress/far_from_origin",
        "stress: the nut 1e5 units from the origin",
        include_str!("../../scenes/stress/far_from_origin.rhai"),
    ),
    (
        "stress/grazing_floor",
        "stress: a floor to the horizon at a grazing angle",
        include_str!("../../scenes/stress/grazing_floor.rhai"),
    ),
    ("stress/inside_solid", "stress: the camera inside a solid", include_str!("../../scenes/stress/inside_solid.rhai")),
    (
        "stress/disc_needle",
        "stress: a disc and a needle scaled 1000:1",
        include_str!("../../scenes/stress/disc_needle.rhai"),
    ),
    (
        "stress/planet",
        "stress: a planet of radius 1e4 under the camera",
        include_str!("../../scenes/stress/planet.rhai"),
    ),
    ("stress/stretched", "stress: non-uniform scale 1000:1", include_str!("../../scenes/stress/stretched.rhai")),
    ("stress/thin_shell", "stress: a shell 1/1000 thick", include_str!("../../scenes/stress/thin_shell.rhai")),
    ("stress/tiny_blends", "stress: smooth blends with k = 1e-6", include_str!("../../scenes/stress/tiny_blends.rhai")),
    (
        "stress/tiny_far_sphere",
        "stress: a 1 cm sphere 80 units away",
        include_str!("../../scenes/stress/tiny_far_sphere.rhai"),
    ),
    ("stress/twist_bend", "stress: twist and bend", include_str!("../../scenes/stress/twist_bend.rhai")),
    ("stress/union400", "stress: a 400-node union built in a loop", include_str!("../../scenes/stress/union400.rhai")),
];

/// The source of a built-in scene, by name.
pub fn builtin_source(name: &str) -> Option<&'static str> {
    BUILTIN_SCENES.iter().find(|(n, _, _)| *n == name).map(|(_, _, s)| *s)
}
