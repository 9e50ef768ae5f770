//! The shadow term against the penumbra model over the continuous ray: what the colour error
//! alone cannot separate from everything else that shading does.

use super::{compare, render_reference};
use crate::render::{Outputs, RenderOptions, View, render};
use crate::scene::Scene;

/// PSNR (dB) of the fast path's [shadows view](View::Shadows) of `scene` against the
/// reference's, whose soft shadows are the minimum over the continuous ray
/// ([`penumbra_reference`](crate::shade::penumbra_reference)) while the fast path samples the
/// march's steps; `None` for a scene without shadows. Renders both at `opts`'s size on the
/// current pool (the reference's cost: a few seconds at 320×180).
pub fn shadow_psnr(scene: &Scene, opts: &RenderOptions) -> Option<f64> {
    scene.lighting.shadows?;
    let opts = opts.with_view(View::Shadows).with_outputs(Outputs::ALL);
    Some(compare(&render(scene, &opts), &render_reference(scene, &opts)).psnr_db)
}
