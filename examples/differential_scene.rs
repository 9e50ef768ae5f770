//! Renders one scene of the random-scene differential suite and its error picture against the
//! f64 reference, to look at a failure: `cargo run --release --example differential_scene --
//! SEED [hard] [WxH] [pixels]` writes `diff_SEED.png` (fast path) and `diff_SEED_error.png`;
//! `pixels` also lists each pixel where one picture hits and the other does not, with both
//! depths and step counts. SEED may also be a fuzz input written as hex bytes (`81,5e,64`, as
//! the regression tests list them): the scene the fuzz target made of those bytes.

use octomarch::fuzzing::differential::{Mix, arbitrary_scene};
use octomarch::{Outputs, RenderOptions, compare_resolved, error_image, render, render_reference};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let first = args.first().ok_or("usage: differential_scene SEED|HEX,BYTES [hard] [WxH] [pixels]")?;
    let mix = if args.iter().any(|a| a == "hard") { Mix::Hard } else { Mix::Plain };
    let size = args.iter().skip(1).find(|a| a.contains('x')).map_or("320x180", String::as_str);
    let (w, h) = size.split_once('x').ok_or("size is WxH")?;
    let (seed, data) = if first.contains(',') {
        let hex = |b: &str| u8::from_str_radix(b.trim().trim_start_matches("0x"), 16);
        (first.replace(',', "_"), first.split(',').map(hex).collect::<Result<Vec<u8>, _>>()?)
    } else {
        (first.clone(), octomarch::fuzzing::differential::seed_bytes(first.parse()?))
    };
    let scene = arbitrary_scene(&mut arbitrary::Unstructured::new(&data), mix).map_err(|e| e.to_string())?;
    let opts = RenderOptions::new(w.parse()?, h.parse()?).with_outputs(Outputs::ALL);
    let (fast, reference) = (render(&scene, &opts), render_reference(&scene, &opts));
    let e = compare_resolved(&scene, &opts, &fast, &reference);
    println!("seed {seed} {mix:?}: {e:?}\ntree: {:?}\ncamera: {:?}", scene.sdf, scene.camera);
    if args.iter().any(|a| a == "pixels") {
        for (i, (f, r)) in fast.depth.iter().zip(&reference.depth).enumerate() {
            if f.is_finite() != r.is_finite() {
                let (x, y) = (i % fast.width as usize, i / fast.width as usize);
                let (fs, rs) = (fast.steps[i], reference.steps[i]);
                println!("({x}, {y}): fast t {f} in {fs} steps, reference t {r} in {rs} steps");
            }
        }
    }
    fast.save_png(std::path::Path::new(&format!("diff_{seed}.png")))?;
    let mut err = fast.clone();
    err.rgba = error_image(&fast, &reference);
    err.save_png(std::path::Path::new(&format!("diff_{seed}_error.png")))?;
    Ok(())
}
