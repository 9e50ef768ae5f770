//! Error of a frame against the reference frame.

use super::reference::{REFERENCE_MAX_STEPS, ambiguous_pixels, below_f32, confirmed_hits};
use crate::render::{Frame, RenderOptions};
use crate::scene::Scene;

/// How far a frame is from the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ErrorReport {
    /// Fraction of pixels hit in one frame and missed in the other.
    pub hit_mismatch: f64,
    /// Root mean square of (depth − reference depth) / reference depth over pixels both hit.
    pub depth_rel_rmse: f64,
    /// Peak signal-to-noise ratio over RGB, dB (infinite for identical frames).
    pub psnr_db: f64,
    /// Largest absolute channel difference, in [0, 1].
    pub max_abs_err: f64,
    /// Pixels whose reference ray reached the reference's own step cap: where the reference is
    /// unsure (shown yellow in the error picture).
    pub reference_exhausted: u64,
    /// Pixels where the frames disagree and the reference's own outcome changes with its ray
    /// turned by a thousandth of a pixel ([`ambiguous_pixels`]); counted by [`compare_resolved`]
    /// only.
    pub reference_ambiguous: u64,
    /// Pixels the reference misses where the frame's hit is a crossing of the f64 tree
    /// ([`confirmed_hits`]): surfaces the reference stepped over. Counted by
    /// [`compare_resolved`] only.
    pub reference_missed: u64,
    /// Pixels the reference hits and the frame misses where the f32 tree, evaluated as the fast
    /// path does, is inside nowhere near the hit ([`below_f32`]): crossings finer than f32 can
    /// show. Counted by [`compare_resolved`] only.
    pub reference_below_f32: u64,
    /// Hit mismatch over the pixels the reference resolved (not counting `reference_exhausted`,
    /// `reference_ambiguous`, `reference_missed` nor `reference_below_f32`).
    pub hit_mismatch_resolved: f64,
}

/// Compares `test` with `reference` (same size).
pub fn compare(test: &Frame, reference: &Frame) -> ErrorReport {
    assert_eq!((test.width, test.height), (reference.width, reference.height), "frames of different sizes");
    let n = (test.width * test.height) as usize;
    assert!(
        test.depth.len() == n && reference.depth.len() == n,
        "comparing frames needs their depth: render with Outputs::ALL"
    );
    let (mut mismatch, mut both, mut depth_se) = (0usize, 0usize, 0.0f64);
    let (mut unsure, mut unsure_mismatch) = (0u64, 0usize);
    for i in 0..n {
        if reference_unsure(reference, i) {
            unsure += 1;
            unsure_mismatch += (test.is_hit(i) != reference.is_hit(i)) as usize;
        }
        match (test.is_hit(i), reference.is_hit(i)) {
            (true, true) => {
                let r = reference.depth[i] as f64;
                let e = (test.depth[i] as f64 - r) / r.max(1e-12);
                depth_se += e * e;
                both += 1;
            }
            (false, false) => {}
            _ => mismatch += 1,
        }
    }
    let (mut se, mut max) = (0.0f64, 0u8);
    for (a, b) in (0..n).map(|i| (test.rgb(i), reference.rgb(i))) {
        for c in 0..3 {
            let d = a[c].abs_diff(b[c]);
            max = max.max(d);
            se += (d as f64) * (d as f64);
        }
    }
    let mse = se / (3 * n).max(1) as f64;
    ErrorReport {
        hit_mismatch: mismatch as f64 / n.max(1) as f64,
        depth_rel_rmse: if both > 0 { (depth_se / both as f64).sqrt() } else { 0.0 },
        psnr_db: if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0 * 255.0 / mse).log10() },
        max_abs_err: max as f64 / 255.0,
        reference_exhausted: unsure,
        reference_ambiguous: 0,
        reference_missed: 0,
        reference_below_f32: 0,
        hit_mismatch_resolved: (mismatch - unsure_mismatch) as f64 / (n as u64 - unsure).max(1) as f64,
    }
}

/// [`compare`] for `test`, a frame of `scene`, where the pixels on which the frames disagree
/// are checked once more: where the frame's hit is a crossing of the f64 tree the reference
/// stepped over ([`confirmed_hits`], `reference_missed`), where the reference's hit is a crossing
/// the f32 tree does not show ([`below_f32`], `reference_below_f32`), and where the reference's
/// own outcome changes with its ray turned by a thousandth of a pixel ([`ambiguous_pixels`],
/// `reference_ambiguous`), the pixel is not counted as an error. Four one-ray reference marches
/// for each pixel left to the last test.
pub fn compare_resolved(scene: &Scene, opts: &RenderOptions, test: &Frame, reference: &Frame) -> ErrorReport {
    let mut e = compare(test, reference);
    let n = test.depth.len();
    let mut disagree: Vec<usize> =
        (0..n).filter(|&i| !reference_unsure(reference, i) && test.is_hit(i) != reference.is_hit(i)).collect();
    let missed = confirmed_hits(scene, opts, test, &disagree);
    take_out(&mut disagree, &missed);
    let fine = below_f32(scene, opts, test, reference, &disagree);
    take_out(&mut disagree, &fine);
    let ambiguous = ambiguous_pixels(scene, opts, reference, &disagree);
    e.reference_missed = missed.len() as u64;
    e.reference_below_f32 = fine.len() as u64;
    e.reference_ambiguous = ambiguous.len() as u64;
    let excused = e.reference_missed + e.reference_below_f32 + e.reference_ambiguous;
    let resolved = n as u64 - e.reference_exhausted - excused;
    e.hit_mismatch_resolved = (disagree.len() - ambiguous.len()) as f64 / resolved.max(1) as f64;
    e
}

/// Removes `part`, a subsequence of `pixels`, from it in one pass.
fn take_out(pixels: &mut Vec<usize>, part: &[usize]) {
    let mut rest = part.iter().peekable();
    pixels.retain(|i| rest.next_if_eq(&i).is_none());
}

/// Whether the reference's ray at pixel `i` ran to the reference's step cap.
fn reference_unsure(reference: &Frame, i: usize) -> bool {
    reference.steps.get(i).is_some_and(|&s| s as u32 >= REFERENCE_MAX_STEPS)
}

/// An error picture: the colour difference amplified 8× in grey; red where only the reference
/// hits (a missed surface), blue where only the frame hits (a phantom surface), yellow where the
/// reference itself ran out of steps (unsure).
pub fn error_image(test: &Frame, reference: &Frame) -> Vec<u8> {
    let mut out = vec![0u8; test.rgba.len()];
    for i in 0..test.depth.len() {
        let px = match (test.is_hit(i), reference.is_hit(i)) {
            _ if reference_unsure(reference, i) => [255, 220, 0],
            (false, true) => [255, 0, 0],
            (true, false) => [0, 96, 255],
            _ => {
                let (a, b) = (test.rgb(i), reference.rgb(i));
                let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
                let g = (d as u32 * 8).min(255) as u8;
                [g, g, g]
            }
        };
        out[i * 4..i * 4 + 4].copy_from_slice(&[px[0], px[1], px[2], 255]);
    }
    out
}
