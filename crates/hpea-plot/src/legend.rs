//! Where a legend goes: the corner that hides the fewest data points.

use plotters::prelude::SeriesLabelPosition;

/// Legend corners tried, in order of preference.
pub(crate) const LEGEND_POSITIONS: [SeriesLabelPosition; 6] = [
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::LowerLeft,
    SeriesLabelPosition::UpperMiddle,
    SeriesLabelPosition::LowerMiddle,
];

pub(crate) const LEGEND_MARGIN: u32 = 10;

pub(crate) const LEGEND_SAMPLE_WIDTH: u32 = 32;

pub(crate) const LEGEND_FONT_SIZE: u32 = 15;

/// Pixel rectangle `(x0, y0, x1, y1)` the legend would occupy at `pos`, as
/// plotters lays it out (see `SeriesLabelStyle::draw`).
pub(crate) fn legend_rect(
    pos: &SeriesLabelPosition,
    (w, h): (i32, i32),
    area: (u32, u32),
) -> (f64, f64, f64, f64) {
    let (aw, ah) = (area.0 as i32, area.1 as i32);
    let x = match pos {
        SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerLeft => 5,
        SeriesLabelPosition::UpperMiddle | SeriesLabelPosition::LowerMiddle => (aw - w) / 2,
        _ => aw - w - 5,
    };
    let y = match pos {
        SeriesLabelPosition::LowerLeft
        | SeriesLabelPosition::LowerRight
        | SeriesLabelPosition::LowerMiddle => ah - h - 5,
        _ => 5,
    };
    (
        f64::from(x),
        f64::from(y),
        f64::from(x + w),
        f64::from(y + h),
    )
}

/// Picks the legend position that covers the least data (counting points
/// and samples along each segment, in pixels).
pub(crate) fn choose_legend_position(
    lines: &[Vec<(f64, f64)>],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    legend_dim: (i32, i32),
    area: (u32, u32),
) -> SeriesLabelPosition {
    let (aw, ah) = (f64::from(area.0), f64::from(area.1));
    let to_px = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0) * aw, (y1 - y) / (y1 - y0) * ah);
    let rects: Vec<_> = LEGEND_POSITIONS
        .iter()
        .map(|p| legend_rect(p, legend_dim, area))
        .collect();
    let mut hits = vec![0usize; rects.len()];
    let mut count = |(px, py): (f64, f64)| {
        for (h, r) in hits.iter_mut().zip(&rects) {
            if px >= r.0 && px <= r.2 && py >= r.1 && py <= r.3 {
                *h += 1;
            }
        }
    };
    for line in lines {
        let mut prev: Option<(f64, f64)> = None;
        for &p in line {
            let cur = to_px(p);
            if let Some(a) = prev {
                let len = (cur.0 - a.0).hypot(cur.1 - a.1);
                let steps = (len / 4.0).ceil().clamp(1.0, 400.0) as usize;
                for k in 1..steps {
                    let t = k as f64 / steps as f64;
                    count((a.0 + (cur.0 - a.0) * t, a.1 + (cur.1 - a.1) * t));
                }
            }
            count(cur);
            prev = Some(cur);
        }
    }
    let best = (0..rects.len()).min_by_key(|&i| hits[i]).unwrap_or(0);
    LEGEND_POSITIONS[best].clone()
}
