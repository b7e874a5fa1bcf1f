//! PNG plots with plotters' bitmap backend and a bundled font (no system font library).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

static FONT: Once = Once::new();

/// Registers the bundled DejaVu Sans as "sans-serif" (once per process).
pub fn ensure_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        // The bytes are a valid TrueType font shipped with the source; failure is a bug.
        register_font("sans-serif", FontStyle::Normal, bytes).unwrap_or_else(|_| panic!("bundled font is invalid"));
    });
}

/// One line of a plot.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// A log–log plot of `series` with first- and second-order reference slopes.
pub fn loglog(path: &Path, title: &str, xlabel: &str, ylabel: &str, series: &[Series]) -> PlotResult {
    ensure_font();
    let positive = |v: &&f64| **v > 0.0 && v.is_finite();
    let xs: Vec<f64> = series.iter().flat_map(|s| s.x.iter()).filter(positive).copied().collect();
    let ys: Vec<f64> = series.iter().flat_map(|s| s.y.iter()).filter(positive).copied().collect();
    if xs.is_empty() || ys.is_empty() {
        return Err("nothing positive to plot on log axes".into());
    }
    let (x0, x1) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max));
    let (y0, y1) = (ys.iter().copied().fold(f64::INFINITY, f64::min), ys.iter().copied().fold(0.0, f64::max));
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0 / 1.3..x1 * 1.3).log_scale(), (y0 / 3.0..y1 * 3.0).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 16))
        .draw()?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> =
            s.x.iter().zip(&s.y).filter(|(x, y)| positive(x) && positive(y)).map(|(x, y)| (*x, *y)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
    }
    // Reference slopes through the upper right of the data.
    for (order, style) in [(1.0, BLACK.mix(0.5)), (2.0, BLACK.mix(0.8))] {
        let y_at = |x: f64| (y0 * y1).sqrt() * (x / x1).powf(order);
        chart
            .draw_series(LineSeries::new(vec![(x0, y_at(x0)), (x1, y_at(x1))], style.stroke_width(1)))?
            .label(format!("slope {order}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style.stroke_width(1)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// A plot of `series` on linear axes.
pub fn lines(path: &Path, title: &str, xlabel: &str, ylabel: &str, series: &[Series]) -> PlotResult {
    ensure_font();
    let finite = |v: &&f64| v.is_finite();
    let xs: Vec<f64> = series.iter().flat_map(|s| s.x.iter()).filter(finite).copied().collect();
    let ys: Vec<f64> = series.iter().flat_map(|s| s.y.iter()).filter(finite).copied().collect();
    if xs.is_empty() {
        return Err("nothing to plot".into());
    }
    let (x0, x1) =
        (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let (mut y0, mut y1) =
        (ys.iter().copied().fold(f64::INFINITY, f64::min), ys.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    if y1 <= y0 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0 - pad..y1 + pad)?;
    chart.configure_mesh().x_desc(xlabel).y_desc(ylabel).label_style(("sans-serif", 16)).draw()?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> = s.x.iter().zip(&s.y).map(|(x, y)| (*x, *y)).collect();
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}
