//! Series colours: the fixed colours of the three actuators and the palette for other lines.

/// Colour for a series label: hybrid black, pneumatic red, electric green
/// (case-insensitive, surrounding whitespace ignored); any other label gets a
/// colour from a palette of further distinct colours, picked by `other_index`
/// (cycled).
pub fn series_color(label: &str, other_index: usize) -> (u8, u8, u8) {
    match label.trim().to_ascii_lowercase().as_str() {
        "hybrid" => (0, 0, 0),
        "pneumatic" => (214, 39, 40),
        "electric" => (0, 150, 0),
        _ => OTHER_COLORS[other_index % OTHER_COLORS.len()],
    }
}

/// Distinct colours for labels that are not one of the three actuators
/// (none of them is black, red or green).
pub(crate) const OTHER_COLORS: [(u8, u8, u8); 8] = [
    (31, 119, 180),  // blue
    (255, 127, 14),  // orange
    (148, 103, 189), // purple
    (140, 86, 75),   // brown
    (227, 119, 194), // pink
    (23, 190, 207),  // cyan
    (188, 189, 34),  // olive
    (127, 127, 127), // grey
];

/// Blends a colour towards white by `amount` in `[0, 1]`.
pub(crate) fn lighten((r, g, b): (u8, u8, u8), amount: f64) -> (u8, u8, u8) {
    let f = |c: u8| -> u8 {
        let c = f64::from(c);
        (c + (255.0 - c) * amount).round().clamp(0.0, 255.0) as u8
    };
    (f(r), f(g), f(b))
}
