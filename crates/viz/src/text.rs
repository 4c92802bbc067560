//! Text as 8×8 bitmap glyphs (font8x8's public-domain basic Latin and Greek sets), so pictures
//! need no system font and look the same on every machine.

use font8x8::UnicodeFonts;

/// The glyph of `c` (rows top to bottom, bit 0 the leftmost pixel); `?` where none exists.
pub(crate) fn glyph(c: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::GREEK_FONTS.get(c))
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .unwrap_or_else(|| font8x8::BASIC_FONTS.get('?').unwrap_or([0; 8]))
}

/// Width in pixels of `s` at `scale` (glyphs are 8 × scale wide; the cell is 7 wide plus 1 gap).
pub(crate) fn width(s: &str, scale: u32) -> u32 {
    s.chars().count() as u32 * 8 * scale
}
