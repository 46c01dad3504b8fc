//! Line/point plots to PNG with plotters (bitmap backend, DejaVu Sans read at run time).

use plotters::prelude::*;
use std::path::Path;

pub use plotters::style::RGBColor;

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

type Result<T> = std::result::Result<T, PlotError>;

fn anyhow(msg: String) -> PlotError {
    PlotError(msg)
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError(e.to_string())
    }
}

/// One data series.
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line (reference data).
    pub markers: bool,
    /// Line or marker colour.
    pub color: RGBColor,
}

/// Colours for successive series.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
];

/// Register a sans-serif font for the labels (once per process).
pub fn init_font() -> Result<()> {
    let candidates = [
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    ];
    let path = candidates
        .iter()
        .find(|p| Path::new(p).exists())
        .ok_or_else(|| {
            anyhow("no DejaVuSans.ttf found (apt-get install fonts-dejavu-core)".into())
        })?;
    let bytes = std::fs::read(path).map_err(|e| anyhow(format!("cannot read {path}: {e}")))?;
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
        .map_err(|_| anyhow(format!("{path} is not a usable font")))?;
    Ok(())
}

/// Whether axis values of magnitude up to `mag` need scientific tick labels.
fn needs_scientific(mag: f64) -> bool {
    mag > 0.0 && !(1e-2..1e6).contains(&mag)
}

/// A tick label for `v` on an axis whose values reach magnitude `mag`.
fn tick_label(v: f64, mag: f64) -> String {
    if needs_scientific(mag) {
        format!("{v:.2e}")
    } else {
        format!("{v}")
    }
}

/// Plot series into a PNG with axis labels and a legend.
pub fn plot(path: &Path, title: &str, xlabel: &str, ylabel: &str, series: &[Series]) -> Result<()> {
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        return Err(anyhow(format!("nothing to plot for {title}")));
    }
    let dy = (y1 - y0).max(1e-12) * 0.05;
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - dy)..(y1 + dy))?;
    let mag = y0.abs().max(y1.abs());
    let tick = |v: &f64| tick_label(*v, mag);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(xlabel)
        .y_desc(ylabel)
        .label_style(("sans-serif", 15));
    // Very small or very large values (an energy of 1e-8 J/m) get scientific labels:
    // the default labels would all read "0.0".
    if needs_scientific(mag) {
        mesh.y_label_formatter(&tick);
    }
    mesh.draw()?;
    for s in series {
        let c = s.color;
        if s.markers {
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, c.filled())))?
                .label(s.name.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    root.present()
        .map_err(|e| anyhow(format!("cannot write {}: {e}", path.display())))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis of 1e-8 J/m energies gets distinct scientific labels; ordinary ranges
    /// keep the default form.
    #[test]
    fn small_values_get_scientific_tick_labels() {
        let mag = 1.75e-8;
        assert!(needs_scientific(mag));
        assert_eq!(tick_label(1.6e-8, mag), "1.60e-8");
        assert_ne!(tick_label(1.6e-8, mag), tick_label(1.7e-8, mag));
        assert!(!needs_scientific(3875.0));
        assert!(!needs_scientific(0.0));
        assert_eq!(tick_label(0.25, 0.5), "0.25");
        assert!(needs_scientific(2.0e6));
    }
}
