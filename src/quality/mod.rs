//! Accuracy: the f64 reference renderer, error metrics against it, and the sweep of run time
//! against error that octomarch's default settings were chosen from.

mod check;
mod metrics;
mod pareto;
mod penumbra;
#[cfg(feature = "plot")]
mod plot;
mod reference;

pub use check::{CheckReport, NodeFindings, check};
pub use metrics::{ErrorReport, compare, compare_resolved, error_image};
pub use pareto::{ParetoPoint, pareto_front, settings_grid, sweep};
pub use penumbra::shadow_psnr;
#[cfg(feature = "plot")]
pub use plot::plot_pareto;
pub use reference::{
    AMBIGUITY_TURN, CONFIRM_SPAN, REFERENCE_FIRST_STEPS, REFERENCE_MAX_STEPS, ambiguous_pixels, below_f32,
    confirmed_hits, reference_settings, render_reference,
};
