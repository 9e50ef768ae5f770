//! The Pareto plot, drawn with the built-in bitmap font (no system fonts needed): run time (log
//! scale) against PSNR and against hit mismatch, the front in red, the article's settings in blue
//! and octomarch's defaults in green.

use super::pareto::ParetoPoint;
use crate::font::Canvas;
use crate::march::MarchSettings;
use std::path::Path;

const W: usize = 1200;
const H: usize = 520;

struct Panel {
    x0: usize,
    y0: usize,
    w: usize,
    h: usize,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl Panel {
    fn px(&self, x: f64, y: f64) -> (i64, i64) {
        let fx = ((x.log10() - self.xr.0) / (self.xr.1 - self.xr.0)).clamp(0.0, 1.0);
        let fy = ((y - self.yr.0) / (self.yr.1 - self.yr.0)).clamp(0.0, 1.0);
        ((self.x0 as f64 + fx * self.w as f64) as i64, (self.y0 as f64 + (1.0 - fy) * self.h as f64) as i64)
    }
}

fn dot(c: &mut Canvas, (x, y): (i64, i64), r: i64, colour: u32, ring: bool) {
    for dy in -r..=r {
        for dx in -r..=r {
            let edge = dx.abs() == r || dy.abs() == r;
            if ring && !edge {
                continue;
            }
            let (px, py) = (x + dx, y + dy);
            if px >= 0 && py >= 0 && (px as usize) < c.width && (py as usize) < c.height {
                c.buf[py as usize * c.width + px as usize] = colour;
            }
        }
    }
}

fn line(c: &mut Canvas, (x0, y0): (usize, usize), (x1, y1): (usize, usize), colour: u32) {
    for y in y0.min(y1)..=y0.max(y1) {
        for x in x0.min(x1)..=x0.max(x1) {
            if x < c.width && y < c.height {
                c.buf[y * c.width + x] = colour;
            }
        }
    }
}

/// Writes the plot of `points` to `path`; `article` and `default` are marked if present.
pub fn plot_pareto(
    points: &[ParetoPoint],
    article: &MarchSettings,
    default: &MarchSettings,
    title: &str,
    path: &Path,
) -> Result<(), image::ImageError> {
    let mut buf = vec![0x00ff_ffffu32; W * H];
    let mut c = Canvas { buf: &mut buf, width: W, height: H };
    let ms: Vec<f64> = points.iter().map(|p| p.ms.max(1e-3)).collect();
    let (lo, hi) = ms.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &m| (a.min(m), b.max(m)));
    let xr = ((lo * 0.8).log10(), (hi * 1.25).log10());
    let db = |p: &ParetoPoint| p.error.psnr_db.min(100.0);
    let (dlo, dhi) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(db(p)), b.max(db(p))));
    let mm_hi = points.iter().map(|p| p.error.hit_mismatch * 100.0).fold(0.0f64, f64::max).max(0.01);
    let panels = [
        Panel { x0: 70, y0: 50, w: 500, h: 400, xr, yr: ((dlo - 2.0).floor(), (dhi + 2.0).ceil()) },
        Panel { x0: 670, y0: 50, w: 500, h: 400, xr, yr: (0.0, mm_hi * 1.1) },
    ];
    c.text(70, 12, 2, title, 0);
    for (k, panel) in panels.iter().enumerate() {
        let (x1, y1) = (panel.x0 + panel.w, panel.y0 + panel.h);
        line(&mut c, (panel.x0, y1), (x1, y1), 0);
        line(&mut c, (panel.x0, panel.y0), (panel.x0, y1), 0);
        for i in 0..=4 {
            let fy = i as f64 / 4.0;
            let v = panel.yr.0 + fy * (panel.yr.1 - panel.yr.0);
            let y = y1 - (fy * panel.h as f64) as usize;
            line(&mut c, (panel.x0 - 4, y), (panel.x0, y), 0);
            let label = if k == 0 { format!("{v:.0}") } else { format!("{v:.2}") };
            c.text(panel.x0.saturating_sub(8 + 6 * label.len()), y - 3, 1, &label, 0);
            let fx = i as f64 / 4.0;
            let x = panel.x0 + (fx * panel.w as f64) as usize;
            let v = 10f64.powf(panel.xr.0 + fx * (panel.xr.1 - panel.xr.0));
            line(&mut c, (x, y1), (x, y1 + 4), 0);
            let label = format!("{v:.1}");
            c.text(x - 3 * label.len(), y1 + 8, 1, &label, 0);
        }
        c.text(panel.x0 + panel.w / 2 - 60, y1 + 24, 1, "ms per frame (log scale)", 0);
        c.text(
            panel.x0,
            panel.y0 - 14,
            1,
            if k == 0 {
                "PSNR vs reference, dB (higher is better)"
            } else {
                "hit mismatch, % of pixels (lower is better)"
            },
            0,
        );
        let y = |p: &ParetoPoint| if k == 0 { db(p) } else { p.error.hit_mismatch * 100.0 };
        for p in points.iter().filter(|p| !p.on_front) {
            dot(&mut c, panel.px(p.ms, y(p)), 1, 0x00a0_a0a0, false);
        }
        for p in points.iter().filter(|p| p.on_front) {
            dot(&mut c, panel.px(p.ms, y(p)), 2, 0x00e0_2020, false);
        }
        for p in points {
            if p.settings == *article {
                dot(&mut c, panel.px(p.ms, y(p)), 6, 0x0020_40ff, true);
            }
            if p.settings == *default {
                dot(&mut c, panel.px(p.ms, y(p)), 8, 0x0000_b000, true);
            }
        }
    }
    c.text(
        70,
        H - 16,
        1,
        "grey: settings swept   red: Pareto front   blue ring: article's settings   green ring: octomarch defaults",
        0,
    );
    let rgba: Vec<u8> = buf.iter().flat_map(|&p| [(p >> 16) as u8, (p >> 8) as u8, p as u8, 255]).collect();
    image::save_buffer_with_format(
        path,
        &rgba,
        W as u32,
        H as u32,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )
}
