//! What a chart shows, independent of how it is drawn: a title, two axes (linear or
//! logarithmic, with a label and an optional range) and line series with a legend label.

/// One axis: its label, log or linear scale, and the range shown (`None`: fitted to the data).
#[derive(Clone, Debug, Default)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            log: false,
            range: None,
        }
    }
    pub fn log(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            log: true,
            range: None,
        }
    }
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// A polyline through `points` (in data coordinates), labelled in the legend.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// RGB colour; `None` takes the next colour of [`palette`].
    pub color: Option<(u8, u8, u8)>,
    /// Draw a marker at each point as well as the line.
    pub markers: bool,
    /// Line width in pixels.
    pub width: u32,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            color: None,
            markers: false,
            width: 2,
        }
    }
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
    pub fn with_color(mut self, rgb: (u8, u8, u8)) -> Self {
        self.color = Some(rgb);
        self
    }
}

/// A whole chart.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    /// Picture size in pixels.
    pub size: (u32, u32),
}

impl Chart {
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Chart {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            size: (1200, 800),
        }
    }
    pub fn push(&mut self, s: Series) -> &mut Self {
        self.series.push(s);
        self
    }

    /// Range of one axis: the given one, or the data's (positive values only on a log axis),
    /// widened a little so that no point lies on the frame.
    pub fn range(&self, axis: usize) -> (f64, f64) {
        let a = if axis == 0 { &self.x } else { &self.y };
        if let Some(r) = a.range {
            return r;
        }
        let vals = self.series.iter().flat_map(|s| {
            s.points
                .iter()
                .map(move |p| if axis == 0 { p.0 } else { p.1 })
        });
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in vals.filter(|v| v.is_finite() && (!a.log || *v > 0.0)) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            return if a.log { (1e-3, 1.0) } else { (0.0, 1.0) };
        }
        if a.log {
            let (l, h) = (lo.log10(), hi.log10());
            let pad = ((h - l) * 0.05).max(0.05);
            (10f64.powf(l - pad), 10f64.powf(h + pad))
        } else {
            let pad = ((hi - lo) * 0.05).max(hi.abs().max(1e-12) * 0.05);
            (lo - pad, hi + pad)
        }
    }
}

/// Tick values of a log axis over `lo..hi` (0 < lo < hi): the labelled ones and the grid
/// lines. The labels are the coarsest of the mantissa sets {1}, {1, 2, 5}, {1, ..., 9} and
/// {1, 1.5, ..., 9.5} per decade that gives at least three of them in the range, else the
/// finest (so that a range narrower than a decade is still labelled: plotters' own log ticks
/// label only the powers of ten); the grid lines are the mantissas 1, ..., 9 (or the labels,
/// if finer).
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    const SETS: [&[f64]; 4] = [
        &[1.0],
        &[1.0, 2.0, 5.0],
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        &[
            1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 8.5, 9.0,
            9.5,
        ],
    ];
    if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
        return (Vec::new(), Vec::new());
    }
    let within = |set: &[f64]| -> Vec<f64> {
        let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mut v = Vec::new();
        for d in d0..=d1 {
            for &m in set {
                // m·10^d, rounded through its decimal text so that labels read 0.3, not
                // 0.30000000000000004.
                let x: f64 = format!("{m}e{d}").parse().expect("a decimal literal");
                if x >= lo && x <= hi {
                    v.push(x);
                }
            }
        }
        v
    };
    let labels = SETS
        .iter()
        .map(|s| within(s))
        .find(|v| v.len() >= 3)
        .unwrap_or_else(|| within(SETS[3]));
    let grid = within(SETS[2]);
    let grid = if grid.len() >= labels.len() {
        grid
    } else {
        labels.clone()
    };
    (labels, grid)
}

/// Distinct colours for series (a colour-blind friendly set, repeated).
pub fn palette(i: usize) -> (u8, u8, u8) {
    const P: [(u8, u8, u8); 10] = [
        (0, 114, 178),
        (213, 94, 0),
        (0, 158, 115),
        (204, 121, 167),
        (230, 159, 0),
        (86, 180, 233),
        (120, 120, 120),
        (0, 0, 0),
        (160, 40, 40),
        (100, 60, 160),
    ];
    P[i % P.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_label_narrow_and_wide_ranges() {
        // Four decades: the powers of ten; grid lines at every mantissa.
        let (l, g) = log_ticks(0.05, 500.0);
        assert_eq!(l, [0.1, 1.0, 10.0, 100.0]);
        // 0.05-0.09, 0.1-0.9, 1-9, 10-90, 100-500.
        assert_eq!(g.len(), 5 + 9 + 9 + 9 + 5, "{g:?}");
        // Under a decade (a dam-break error 0.15-0.21): 0.15, 0.2 from the finest set.
        let (l, _) = log_ticks(0.14, 0.22);
        assert_eq!(l, [0.15, 0.2]);
        let (l, _) = log_ticks(0.14, 0.5);
        assert_eq!(l, [0.2, 0.3, 0.4, 0.5]);
        let (l, _) = log_ticks(8.0, 60.0);
        assert_eq!(l, [10.0, 20.0, 50.0]);
        assert_eq!(log_ticks(0.0, 1.0), (vec![], vec![]));
    }

    #[test]
    fn log_range_ignores_non_positive_values() {
        let mut c = Chart::new("t", Axis::log("x"), Axis::linear("y"));
        c.push(Series::line(
            "a",
            vec![(0.0, 1.0), (1.0, 2.0), (100.0, 3.0)],
        ));
        let (lo, hi) = c.range(0);
        assert!(
            lo > 0.0 && lo < 1.0 && hi > 100.0 && hi < 200.0,
            "{lo} {hi}"
        );
        let (lo, hi) = c.range(1);
        assert!(lo < 1.0 && hi > 3.0);
    }
}
