//! `octomarch export`: the scene as a Shadertoy GLSL image shader or as a WGSL compute shader.

use crate::Failure;
use crate::args::{ExportArgs, check_time, parse_size};
use crate::render_cmd::write_file;

pub fn run(a: ExportArgs) -> Result<(), Failure> {
    let t = check_time(a.scene.time)?;
    let (w, h) = parse_size(&a.scene.size)?;
    let script = octomarch::load_script(&a.scene.scene)?;
    let scene = crate::load_scene(&a.scene.scene, t)?;
    let animated = script.is_animated(t);
    let mut note = format!(
        "octomarch {}: scene '{}' at t = {t}, exported from the same simplified tree the CPU renders.",
        env!("CARGO_PKG_VERSION"),
        a.scene.scene
    );
    if animated {
        note.push_str(&format!(
            "\nThe scene moves with t; its numbers are baked at t = {t} (export another --time for another frame)."
        ));
    }
    let text = if a.glsl {
        note.push_str("\nPaste into Shadertoy's Image tab: mainImage, iResolution (iTime is not read).");
        octomarch::export_glsl(&scene, &note)
    } else {
        note.push_str(&format!(
            "\nA compute shader for a {w}x{h} frame, 8x8 workgroups: @binding(1) receives RGBA8 pixels (u32, rows top first), 2 depth, 3 steps."
        ));
        octomarch::export_wgsl(&scene, w, h, &note)
    }
    .map_err(|e| Failure::input(format!("{}: {e}", a.scene.scene)))?;
    match a.output.as_deref() {
        None | Some("-") => {
            print!("{text}");
            Ok(())
        }
        Some(path) => {
            write_file(text.as_bytes(), path)?;
            eprintln!("exported {} as {} -> {path}", a.scene.scene, if a.glsl { "GLSL" } else { "WGSL" });
            Ok(())
        }
    }
}
