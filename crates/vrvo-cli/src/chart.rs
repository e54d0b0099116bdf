//! Line charts for the report (planning time against the number of agents).

use std::io::Write;
use std::path::Path;

use plotters::prelude::*;

use crate::atomic::write_atomically;
use crate::error::{Failure, OutputError};
use crate::palette::agent_colour;

/// One line of a chart: a name for the legend and its points `(x, y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Points, in order of x.
    pub points: Vec<(f64, f64)>,
}

/// Draws `series` as lines with markers on linear axes from zero, with a legend, as an SVG image
/// written atomically. Non-finite points are left out.
///
/// # Errors
/// [`OutputError::Plot`] if plotting fails, otherwise an I/O error.
pub fn write_line_chart(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), OutputError> {
    let path = path.as_ref();
    let finite = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite();
    let max = |f: fn(&(f64, f64)) -> f64| {
        series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| finite(p)).map(f))
            .fold(0.0, f64::max)
    };
    let (x_max, y_max) = (max(|p| p.0).max(1.0) * 1.05, max(|p| p.1).max(1e-3) * 1.15);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 480)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error>> {
            root.fill(&WHITE)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 20))
                .margin(16)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..x_max, 0.0..y_max)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let [r, g, b] = agent_colour(k);
                let colour = RGBColor(r, g, b);
                let points: Vec<(f64, f64)> =
                    s.points.iter().copied().filter(|p| finite(p)).collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                chart.draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, 4, colour.filled())),
                )?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| Failure::Plot(e.to_string()).at(path.to_owned()))?;
    }
    write_atomically(path, |out| Ok(out.write_all(svg.as_bytes())?))
}
