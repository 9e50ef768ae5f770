//! The Pareto plot, drawn by plotters with DejaVu Sans registered from bytes (no system fonts
//! needed): run time (log scale) against PSNR and against hit mismatch, the front in red, the
//! article's settings in blue and octomarch's defaults in green.

use super::pareto::ParetoPoint;
use crate::scene::Settings;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (1400, 600);
const FONT: &str = "sans-serif";
const GREY: RGBColor = RGBColor(160, 160, 160);
const FRONT: RGBColor = RGBColor(224, 32, 32);
const ARTICLE: RGBColor = RGBColor(32, 64, 255);
const DEFAULTS: RGBColor = RGBColor(0, 176, 0);

/// One kind of mark: its legend label, which points it marks, its dot radius, its legend radius
/// and its style.
type Mark<'a> = (&'a str, &'a dyn Fn(&ParetoPoint) -> bool, i32, i32, ShapeStyle);

/// Registers DejaVu Sans as plotters' sans-serif face, once per process.
fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "cannot load the DejaVu Sans font".to_string())
        })
        .clone()
}

/// Writes the plot of `points` to `path` (a PNG); `article` and `default` are marked if present.
pub fn plot_pareto(
    points: &[ParetoPoint],
    article: &Settings,
    default: &Settings,
    title: &str,
    path: &Path,
) -> Result<(), String> {
    register_font()?;
    draw(points, article, default, title, path).map_err(|e| e.to_string())
}

fn draw(
    points: &[ParetoPoint],
    article: &Settings,
    default: &Settings,
    title: &str,
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 24))?;
    let (lo, hi) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.ms.max(1e-3)), b.max(p.ms)));
    let (lo, hi) = if lo.is_finite() && hi > lo { (lo * 0.8, hi * 1.25) } else { (0.1, 10.0) };
    let db = |p: &ParetoPoint| p.error.psnr_db.min(100.0);
    let (dlo, dhi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(db(p)), b.max(db(p))));
    let (dlo, dhi) = if dlo.is_finite() { ((dlo - 2.0).floor(), (dhi + 2.0).ceil()) } else { (0.0, 100.0) };
    let mismatch_hi = points.iter().map(|p| p.error.hit_mismatch * 100.0).fold(0.0f64, f64::max).max(0.01) * 1.1;
    let panels = root.split_evenly((1, 2));
    for (k, area) in panels.iter().enumerate() {
        let psnr = k == 0;
        let (y_desc, yr) = if psnr {
            ("PSNR against the reference, dB (higher is better)", dlo..dhi)
        } else {
            ("hit mismatch, % of pixels (lower is better)", 0.0..mismatch_hi)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d((lo..hi).log_scale().with_key_points(log_ticks(lo, hi)), yr)?;
        chart
            .configure_mesh()
            .x_desc("ms per frame (log scale)")
            .x_label_formatter(&|v| tick(*v))
            .y_desc(y_desc)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .draw()?;
        let y = |p: &ParetoPoint| if psnr { db(p) } else { p.error.hit_mismatch * 100.0 };
        let at = |p: &ParetoPoint| (p.ms.max(1e-3), y(p));
        let marks: [Mark; 4] = [
            ("settings swept", &|p| !p.on_front, 2, 3, GREY.filled()),
            ("Pareto front", &|p| p.on_front, 3, 3, FRONT.filled()),
            ("the article's settings", &|p| p.settings == *article, 8, 6, ARTICLE.stroke_width(2)),
            ("octomarch's defaults", &|p| p.settings == *default, 10, 6, DEFAULTS.stroke_width(2)),
        ];
        for (label, shown, radius, legend, style) in marks {
            chart
                .draw_series(points.iter().filter(|p| shown(p)).map(|p| Circle::new(at(p), radius, style)))?
                .label(label)
                .legend(move |(x, y)| Circle::new((x, y), legend, style));
        }
        if psnr {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font((FONT, 15))
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// Ticks for a log axis over `[lo, hi]`: 1, 2 and 5 of each decade, or every digit where that
/// gives fewer than four (plotters' own log ticks are powers of ten only, so a sweep between 1.3
/// and 4.5 ms had none).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let decades = lo.log10().floor() as i32..=hi.log10().ceil() as i32;
    let ticks = |digits: &[f64]| -> Vec<f64> {
        decades
            .clone()
            .flat_map(|e| digits.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let sparse = ticks(&[1.0, 2.0, 5.0]);
    if sparse.len() >= 4 { sparse } else { ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]) }
}

/// A tick label with three significant digits and no trailing zeros (log-scale ticks such as
/// 0.30000000000000004 otherwise print in full).
fn tick(v: f64) -> String {
    let decimals = (2 - v.abs().max(1e-9).log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

#[cfg(test)]
mod tests {
    use super::log_ticks;

    #[test]
    fn log_axes_get_ticks_inside_their_range() {
        assert_eq!(log_ticks(1.09, 5.6), vec![2.0, 3.0, 4.0, 5.0]);
        assert_eq!(log_ticks(0.8, 120.0), vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]);
    }
}
