//! Shading: normals from the gradient, the article's Phong model, soft shadows and ambient
//! occlusion — generic over the lane type, run only for lanes that hit.

mod fog;
mod normals;
mod occlusion;
mod penumbra;
mod phong;
mod shadow;

pub use fog::Fog;
pub use normals::{GRAZING_NORMAL, NormalMode, NormalSettings, facing, normal};
pub use occlusion::{AO_REACH, ambient_occlusion};
pub use penumbra::{PENUMBRA_TOLERANCE, penumbra_reference};
pub use phong::{Light, Lighting, shade_material};
pub use shadow::{NEAR_SLACK, NearTree, ShadowRays, near_exact_limit, near_reach_limit, soft_shadow, soft_shadow_near};
