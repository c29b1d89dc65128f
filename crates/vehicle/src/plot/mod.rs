//! Figures as PNG and SVG (plotters, an embedded font, no system
//! libraries): the paper's (`vehsim compare --plot`: Fig. 9, the road;
//! Figs. 10-12, the chassis' vertical acceleration, velocity and position,
//! every method overlaid; for a spatial model the road of each track and
//! the chassis' height, roll, pitch and vertical acceleration), and the
//! ride analysis's (`vehsim response`, `road` and `ride --plot`: log-log
//! transmissibilities and spectra, time histories).

mod kinematics;
mod paper;
mod ride;

pub use kinematics::write_kinematics_figures;
pub use paper::write_figures;
pub use ride::{write_response_figures, write_ride_figures, write_road_figures};

use std::path::{Path, PathBuf};
use std::sync::Once;

use crate::output::write_file_atomically;
use crate::{Error, Method};
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// One line of a figure.
pub(crate) struct Line {
    /// The legend's entry (none: not in the legend).
    pub(crate) label: Option<String>,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) colour: RGBColor,
    /// Dash length and gap in pixels (0: solid).
    pub(crate) dash: (u32, u32),
}

/// How a figure's axes are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scale {
    /// Both linear.
    Linear,
    /// Both logarithmic (spectra, transmissibilities): points that are not
    /// positive are left out.
    LogLog,
}

/// One figure: its file (without extension), what its axes say and its
/// lines.
pub(crate) struct Figure {
    pub(crate) file: String,
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) scale: Scale,
    pub(crate) lines: Vec<Line>,
    /// Text at data coordinates `(x, y)`.
    pub(crate) notes: Vec<(f64, f64, String)>,
}

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 560;

/// The colours and dashes of a figure's lines, in order.
pub(crate) const PALETTE: [(RGBColor, (u32, u32)); 4] = [
    (RGBColor(20, 20, 20), (0, 0)),
    (RGBColor(31, 119, 180), (14, 8)),
    (RGBColor(44, 160, 44), (6, 10)),
    (RGBColor(214, 39, 40), (2, 8)),
];

fn style(method: Method) -> (RGBColor, (u32, u32)) {
    match method {
        Method::Recursive => PALETTE[0],
        Method::Superelement => PALETTE[1],
        Method::VelocityTransform => PALETTE[2],
        Method::Cartesian => PALETTE[3],
    }
}

/// Axis numbers without "-0" and with as few digits as the range needs.
fn tick(v: f64, span: f64) -> String {
    let digits = if span > 0.0 { (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
    let s = format!("{v:.digits$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        format!("{:.digits$}", 0.0)
    } else {
        s
    }
}

/// A logarithmic axis's number: three significant digits, in powers of
/// ten outside 0.001-10000.
fn log_tick(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return String::new();
    }
    let exponent = v.log10().floor();
    let mantissa = (v / 10f64.powf(exponent) * 100.0).round() / 100.0;
    if !(-3.0..=4.0).contains(&exponent) {
        return if mantissa == 1.0 {
            format!("1e{exponent}")
        } else {
            format!("{mantissa}e{exponent}")
        };
    }
    let value = mantissa * 10f64.powf(exponent);
    let digits = (2.0 - exponent).max(0.0) as usize;
    let s = format!("{value:.digits$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}

impl Figure {
    /// The lines' points that the scale can show.
    fn shown(&self, line: &Line) -> Vec<(f64, f64)> {
        match self.scale {
            Scale::Linear => line.points.clone(),
            Scale::LogLog => line
                .points
                .iter()
                .copied()
                .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
                .collect(),
        }
    }

    /// The data's extent `(x0, x1, y0, y1)`, padded vertically.
    fn extent(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for line in &self.lines {
            for (x, y) in self.shown(line) {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        if !x0.is_finite() {
            // Nothing to show: a unit frame.
            return (1.0, 10.0, 1.0, 10.0);
        }
        match self.scale {
            Scale::Linear => {
                let pad = 0.06 * (y1 - y0).max(1e-9);
                let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
                (x0, x1, y0 - pad, y1 + pad)
            }
            Scale::LogLog => {
                let pad = ((y1 / y0).max(10.0)).powf(0.04);
                let x1 = if x1 > x0 { x1 } else { 10.0 * x0 };
                (x0, x1, y0 / pad, y1 * pad)
            }
        }
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1, y0, y1) = f.extent();
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&f.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(86);
    match f.scale {
        Scale::Linear => {
            let (xs, ys) = (x1 - x0, y1 - y0);
            let chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
            finish(chart, f, &|v| tick(*v, xs), &|v| tick(*v, ys))?;
        }
        Scale::LogLog => {
            let chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(err)?;
            finish(chart, f, &|v| log_tick(*v), &|v| log_tick(*v))?;
        }
    }
    root.present().map_err(err)
}

/// The mesh, the lines and the legend of a chart of any scale.
fn finish<'a, DB, X, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
    f: &Figure,
    x_format: &dyn Fn(&f64) -> String,
    y_format: &dyn Fn(&f64) -> String,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    chart
        .configure_mesh()
        .x_desc(&f.x_label)
        .y_desc(&f.y_label)
        .axis_desc_style(("sans-serif", 17))
        .label_style(("sans-serif", 14))
        .x_label_formatter(x_format)
        .y_label_formatter(y_format)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for line in &f.lines {
        let stroke = ShapeStyle { color: line.colour.to_rgba(), filled: false, stroke_width: 2 };
        let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 24, y)], stroke);
        let points = f.shown(line);
        let series = if line.dash.0 == 0 {
            chart.draw_series(LineSeries::new(points, stroke)).map_err(err)?
        } else {
            chart
                .draw_series(DashedLineSeries::new(points, line.dash.0, line.dash.1, stroke))
                .map_err(err)?
        };
        if let Some(label) = &line.label {
            series.label(label.clone()).legend(legend);
        }
    }
    let grey = ("sans-serif", 15).into_font().color(&RGBColor(90, 90, 90));
    chart
        .draw_series(
            f.notes.iter().map(|(x, y, text)| Text::new(text.clone(), (*x, *y), grey.clone())),
        )
        .map_err(err)?;
    if f.lines.iter().filter(|l| l.label.is_some()).count() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans is valid; plotters only fails on a malformed font.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Writes `figures` into `dir` (created if missing) as PNG and SVG, each
/// file appearing only once complete; returns the files written.
///
/// # Errors
/// [`Error::Write`] when `dir` or a file cannot be written, or a figure
/// cannot be drawn.
pub(crate) fn write_all(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>, Error> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_owned(), source })?;
    let mut written = Vec::new();
    for f in figures {
        let drawing =
            |e: String| Error::Write { path: dir.join(&f.file), source: std::io::Error::other(e) };
        // PNG: drawn to a temporary file beside the target, renamed when done.
        let png = dir.join(format!("{}.png", f.file));
        // (The encoder takes the format from the extension: keep `.png` last.)
        let temp = dir.join(format!(".{}.{}.tmp.png", f.file, std::process::id()));
        let result = draw(BitMapBackend::new(&temp, (WIDTH, HEIGHT)).into_drawing_area(), f)
            .and_then(|()| std::fs::rename(&temp, &png).map_err(|e| e.to_string()));
        if let Err(e) = result {
            let _ = std::fs::remove_file(&temp);
            return Err(drawing(e));
        }
        written.push(png);
        // SVG: drawn to memory, written atomically.
        let mut svg = String::new();
        draw(SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area(), f)
            .map_err(drawing)?;
        let path = dir.join(format!("{}.svg", f.file));
        write_file_atomically(&path, |w| w.write_all(svg.as_bytes()))?;
        written.push(path);
    }
    Ok(written)
}
