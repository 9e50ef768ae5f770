//! Shading: normals from the gradient, the article's Phong model, soft shadows and ambient
//! occlusion — generic over the lane type, run only for lanes that hit.

mod effects;
mod fog;
mod normals;
mod phong;

pub use effects::{AO_REACH, ambient_occlusion, soft_shadow};
pub use fog::Fog;
pub use normals::normal;
pub use phong::{Light, Lighting, shade_material};
