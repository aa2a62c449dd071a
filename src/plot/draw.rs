//! Drawing one [`Figure`] with plotters, the same code for the PNG and the SVG backend.

use super::PlotError;
use super::font::FAMILY;
use super::read::{Axis, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure size [px]; text sizes below are chosen for it.
const SIZE: (u32, u32) = (1200, 800);

/// Distinct colours that stay apart for colour-blind readers (Okabe-Ito), then a few more.
const PALETTE: &[RGBColor] = &[
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
    RGBColor(127, 127, 127),
    RGBColor(148, 103, 189),
];

/// Writes `fig` to `file`, PNG or SVG by its extension.
pub fn figure(fig: &Figure, file: &Path) -> Result<(), PlotError> {
    let err = |message: String| PlotError::Draw { file: file.to_path_buf(), message };
    if file.extension().is_some_and(|e| e == "svg") {
        let root = SVGBackend::new(file, SIZE).into_drawing_area();
        render(&root, fig).map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))
    } else {
        let root = BitMapBackend::new(file, SIZE).into_drawing_area();
        render(&root, fig).map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn render<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (xr, yr) = ranges(fig);
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FAMILY, 34))
        .margin(24)
        .x_label_area_size(70)
        .y_label_area_size(120)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    let x_fmt = tick_format(xr, fig.axis == Axis::Time);
    let y_fmt = tick_format(yr, true);
    let integer_x = fig.axis != Axis::Time;
    let x_formatter = move |v: &f64| {
        if !integer_x {
            x_fmt(*v)
        } else if (v - v.round()).abs() > 1e-9 {
            String::new()
        } else {
            format!("{}", v.round() as i64)
        }
    };
    let y_formatter = move |v: &f64| y_fmt(*v);
    let y_label = fig.y_label();
    chart
        .configure_mesh()
        .x_desc(fig.x_label())
        .y_desc(&y_label)
        .label_style((FAMILY, 22))
        .axis_desc_style((FAMILY, 26))
        .x_labels(x_label_count(fig, xr))
        .y_labels(10)
        .x_label_formatter(&x_formatter)
        .y_label_formatter(&y_formatter)
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;

    for (i, curve) in fig.curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let points: Vec<(f64, f64)> = curve
            .x
            .iter()
            .zip(&curve.y)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| (*x, *y))
            .collect();
        let markers = fig.axis != Axis::Time && points.len() <= 200;
        chart
            .draw_series(LineSeries::new(points.iter().copied(), colour.stroke_width(3)))?
            .label(curve.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(4)));
        if markers {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))?;
        }
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 22))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(150, 150, 150))
        .position(legend_corner(fig, xr, yr))
        .margin(12)
        .draw()?;
    Ok(())
}

/// Axis ranges covering every finite point with a 5% margin; a flat or empty series gets a
/// range around its value so the axis is still readable.
fn ranges(fig: &Figure) -> ((f64, f64), (f64, f64)) {
    let finite = |v: &&f64| v.is_finite();
    let xs = fig.curves.iter().flat_map(|c| c.x.iter().filter(finite));
    let ys = fig.curves.iter().flat_map(|c| c.y.iter().filter(finite));
    let x = if fig.axis == Axis::Time {
        pad(bounds(xs), 0.0)
    } else {
        // Whole drops/records: half a step either side so end markers are not cut.
        let (lo, hi) = bounds(xs).unwrap_or((1.0, 1.0));
        (lo - 0.5, hi + 0.5)
    };
    (x, pad(bounds(ys), 0.05))
}

fn bounds<'a>(vals: impl Iterator<Item = &'a f64>) -> Option<(f64, f64)> {
    vals.fold(None, |acc, &v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

fn pad(b: Option<(f64, f64)>, frac: f64) -> (f64, f64) {
    match b {
        None => (0.0, 1.0),
        Some((lo, hi)) if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) => {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - d, hi + d)
        }
        Some((lo, hi)) => {
            let m = frac * (hi - lo);
            (lo - m, hi + m)
        }
    }
}

/// About one label per drop up to 20 drops, else plotters' choice of round steps.
fn x_label_count(fig: &Figure, xr: (f64, f64)) -> usize {
    match fig.axis {
        Axis::Time => 10,
        _ => (((xr.1 - xr.0) as usize) + 1).clamp(2, 20),
    }
}

/// Tick text for values spanning `range`: plain decimals with just enough places for a tenth
/// of the span (one more where a tick needs it), scientific notation for very large or small
/// magnitudes.
fn tick_format(range: (f64, f64), allow_sci: bool) -> impl Fn(f64) -> String {
    let span = (range.1 - range.0).abs().max(f64::MIN_POSITIVE);
    let mag = range.0.abs().max(range.1.abs());
    let sci = allow_sci && !(1e-3..1e5).contains(&mag) && mag > 0.0;
    let step = span / 10.0;
    // The small tolerance keeps a step of 0.000995 at 3 places, like the 0.001 it rounds to.
    let decimals = (-(step.log10() + 0.01).floor()).clamp(0.0, 9.0) as usize;
    // Mantissa places: the decades between the largest value and the tick spacing.
    let sci_decimals = ((mag.log10() + 0.01).floor() - (step.log10() + 0.01).floor()).clamp(1.0, 8.0) as usize;
    move |v: f64| {
        if v == 0.0 {
            "0".to_string()
        } else if sci {
            format!("{v:.sci_decimals$e}")
        } else {
            let scale = 10f64.powi(decimals as i32);
            let exact = ((v * scale).round() / scale - v).abs() <= 1e-6 * step;
            let d = if exact { decimals } else { decimals + 1 };
            format!("{v:.d$}")
        }
    }
}

/// The corner of the plot with the fewest points under a legend-sized box, so the legend hides
/// as little data as possible.
fn legend_corner(fig: &Figure, xr: (f64, f64), yr: (f64, f64)) -> SeriesLabelPosition {
    // Legend box as fractions of the plot: about a third wide, 6% high per entry.
    let (w, h) = (0.4, (0.06 * fig.curves.len() as f64 + 0.04).min(0.9));
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - w, 1.0 - h),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - h),
        (SeriesLabelPosition::LowerRight, 1.0 - w, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let mut counts = [0usize; 4];
    for c in &fig.curves {
        for (x, y) in c.x.iter().zip(&c.y) {
            let u = (x - xr.0) / (xr.1 - xr.0);
            let v = (y - yr.0) / (yr.1 - yr.0);
            for (n, (_, u0, v0)) in counts.iter_mut().zip(&corners) {
                if u >= *u0 && u <= u0 + w && v >= *v0 && v <= v0 + h {
                    *n += 1;
                }
            }
        }
    }
    // Ties keep the earlier corner: upper right is the usual place.
    let best = (0..4).min_by_key(|&i| (counts[i], i)).unwrap_or(0);
    corners[best].0.clone()
}
