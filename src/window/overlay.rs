//! The window's text overlay: lines of text in font8x8's public-domain 8×8 glyphs on a darkened
//! backdrop, drawn into the 0RGB buffer the window presents.

use font8x8::legacy::BASIC_LEGACY;

/// Glyph cell width in font pixels.
pub const ADVANCE: usize = 8;
/// Line height in font pixels (8 of glyph, 2 of spacing).
pub const LINE: usize = 10;

/// A 0RGB pixel buffer to draw text on, each font pixel `scale`² screen pixels.
pub struct Overlay<'a> {
    /// Pixels, row-major.
    pub buf: &'a mut [u32],
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Screen pixels per font pixel, each way.
    pub scale: usize,
}

impl Overlay<'_> {
    /// Draws `text` with its top-left corner at (x, y); characters outside ASCII show as `?`.
    pub fn text(&mut self, x: usize, y: usize, text: &str, colour: u32) {
        let scale = self.scale;
        for (i, ch) in text.chars().enumerate() {
            let code = if ch.is_ascii() { ch as usize } else { '?' as usize };
            let gx = x + i * ADVANCE * scale;
            // Each row is a byte whose lowest bit is the leftmost pixel.
            for (row, bits) in BASIC_LEGACY[code].iter().enumerate() {
                for col in (0..8).filter(|c| bits >> c & 1 == 1) {
                    for (dy, dx) in (0..scale).flat_map(|dy| (0..scale).map(move |dx| (dy, dx))) {
                        let (px, py) = (gx + col * scale + dx, y + row * scale + dy);
                        if px < self.width && py < self.height {
                            self.buf[py * self.width + px] = colour;
                        }
                    }
                }
            }
        }
    }

    /// Darkens the top-left `w`×`h` rectangle (the backdrop) so text stays readable on any scene.
    pub fn darken(&mut self, w: usize, h: usize) {
        for py in 0..h.min(self.height) {
            for c in &mut self.buf[py * self.width..py * self.width + w.min(self.width)] {
                *c = (*c >> 2) & 0x003f_3f3f;
            }
        }
    }
}
