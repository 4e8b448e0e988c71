//! Tracks: a closed centre line through control points (a Catmull-Rom spline), a width, and
//! optional elevation and banking at each point; their text format (see `tracks/README.md`); and
//! the centre line sampled every [`SAMPLE_SPACING`] metres for the game to query.

use std::path::Path;

/// Metres between centre-line samples.
pub const SAMPLE_SPACING: f64 = 0.5;
/// The first line of every track file.
pub const HEADER: &str = "dagger-lab track 1";
/// The farthest a control point may lie from the origin along x or y, metres.
pub const MAX_EXTENT: f64 = 10_000.0;
/// The most control points a track may have.
pub const MAX_POINTS: usize = 1_000;
/// The longest centre line, metres (200,000 samples).
pub const MAX_LENGTH: f64 = 100_000.0;

/// One control point of the centre line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlPoint {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Road width here, metres.
    pub width: f64,
    /// Height of the road surface, metres.
    pub elevation: f64,
    /// Roll of the road surface, degrees (positive raises the left edge).
    pub bank: f64,
}

/// Colours of the scene, 8-bit sRGB.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Colours {
    /// The road's colour.
    pub road: [u8; 3],
    /// The edge kerbs alternate between these two.
    pub kerb: [[u8; 3]; 2],
    /// The background's colour.
    pub space: [u8; 3],
}

impl Default for Colours {
    fn default() -> Self {
        Colours {
            road: [70, 70, 80],
            kerb: [[220, 40, 40], [240, 240, 240]],
            space: [8, 8, 24],
        }
    }
}

/// A point of the sampled centre line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Height, metres.
    pub z: f64,
    /// Direction of travel, radians.
    pub heading: f64,
    /// Road width, metres.
    pub width: f64,
    /// Bank angle, degrees.
    pub bank: f64,
    /// Distance along the centre line from the start, metres.
    pub s: f64,
}

/// A track, read-only while it is driven.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Its name (a built-in's, or the file's).
    pub name: String,
    /// Its colours.
    pub colours: Colours,
    /// The control points the centre line passes through.
    pub points: Vec<ControlPoint>,
    samples: Vec<Sample>,
    length: f64,
}

/// The built-in tracks, by name: the repository's `tracks/` folder, compiled in (through the
/// crate's `tracks` link to it, which `cargo package` follows).
pub const BUILT_IN_TRACKS: [(&str, &str); 3] = [
    ("oval", include_str!("../tracks/oval.txt")),
    ("kidney", include_str!("../tracks/kidney.txt")),
    ("star", include_str!("../tracks/star.txt")),
];

/// The built-in tracks' names, as errors and help list them: `oval, kidney, star`.
pub fn built_in_names() -> String {
    BUILT_IN_TRACKS.map(|(name, _)| name).join(", ")
}

/// A track file that does not follow the format; `line` counts from 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}{}: {problem}", at_line(*.line))]
pub struct TrackError {
    /// The file (or built-in track) it came from.
    pub source_name: String,
    /// The line, from 1 (0: the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub problem: String,
}

/// `, line N` for errors in the text, nothing for a file that could not be read (line 0).
fn at_line(line: usize) -> String {
    if line > 0 {
        format!(", line {line}")
    } else {
        String::new()
    }
}

fn catmull_rom(p0: f64, p1: f64, p2: f64, p3: f64, t: f64) -> f64 {
    let t2 = t * t;
    0.5 * (2.0 * p1
        + (p2 - p0) * t
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t2 * t)
}

impl Track {
    /// Builds a track from at least 4 control points.
    pub fn new(name: &str, points: Vec<ControlPoint>, colours: Colours) -> Result<Track, String> {
        if points.len() > MAX_POINTS {
            return Err(format!(
                "a track has at most {MAX_POINTS} control points, found {}",
                points.len()
            ));
        }
        if points.len() < 4 {
            return Err(format!(
                "a track needs at least 4 control points, found {}",
                points.len()
            ));
        }
        let n = points.len();
        // A dense walk along the spline, then resampled at equal arc length.
        let steps = 200;
        let mut dense: Vec<[f64; 5]> = Vec::with_capacity(n * steps);
        for i in 0..n {
            let [p0, p1, p2, p3] = [
                points[(i + n - 1) % n],
                points[i],
                points[(i + 1) % n],
                points[(i + 2) % n],
            ];
            for k in 0..steps {
                let t = k as f64 / steps as f64;
                let f =
                    |g: fn(&ControlPoint) -> f64| catmull_rom(g(&p0), g(&p1), g(&p2), g(&p3), t);
                // Width, elevation and bank blend linearly, so they never overshoot.
                let lerp = |g: fn(&ControlPoint) -> f64| g(&p1) + (g(&p2) - g(&p1)) * t;
                dense.push([
                    f(|p| p.x),
                    f(|p| p.y),
                    lerp(|p| p.elevation),
                    lerp(|p| p.width),
                    lerp(|p| p.bank),
                ]);
            }
        }
        let mut cumulative = vec![0.0];
        for k in 1..=dense.len() {
            let (a, b) = (dense[k - 1], dense[k % dense.len()]);
            cumulative.push(cumulative[k - 1] + (b[0] - a[0]).hypot(b[1] - a[1]));
        }
        let length = *cumulative.last().expect("non-empty");
        if length < 10.0 {
            return Err(format!("the centre line is only {length:.1} m long"));
        }
        if length > MAX_LENGTH {
            return Err(format!(
                "the centre line is {length:.0} m long, more than the {MAX_LENGTH:.0} m a track may be"
            ));
        }
        let count = (length / SAMPLE_SPACING).round() as usize;
        let mut samples = Vec::with_capacity(count);
        let mut j = 0;
        for k in 0..count {
            let s = k as f64 * length / count as f64;
            while cumulative[j + 1] < s {
                j += 1;
            }
            let span = (cumulative[j + 1] - cumulative[j]).max(1e-12);
            let t = (s - cumulative[j]) / span;
            let (a, b) = (dense[j], dense[(j + 1) % dense.len()]);
            let at = |i: usize| a[i] + (b[i] - a[i]) * t;
            samples.push(Sample {
                x: at(0),
                y: at(1),
                z: at(2),
                heading: 0.0,
                width: at(3),
                bank: at(4),
                s,
            });
        }
        for k in 0..count {
            let (prev, next) = (samples[(k + count - 1) % count], samples[(k + 1) % count]);
            samples[k].heading = (next.y - prev.y).atan2(next.x - prev.x);
        }
        Ok(Track {
            name: name.to_string(),
            colours,
            points,
            samples,
            length,
        })
    }

    /// Length of the centre line, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The centre line, sampled evenly.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// The sample `distance` metres along the centre line from sample `from` (wrapping).
    pub fn ahead(&self, from: usize, distance: f64) -> &Sample {
        let n = self.samples.len();
        let steps = (distance / (self.length / n as f64)).round() as i64;
        &self.samples[(from as i64 + steps).rem_euclid(n as i64) as usize]
    }

    /// Index of the sample nearest `(x, y)`, searching `window` samples either side of `hint`
    /// (`None`: the whole line).
    pub fn nearest(&self, x: f64, y: f64, hint: Option<usize>, window: usize) -> usize {
        let n = self.samples.len();
        let d2 = |k: usize| (self.samples[k].x - x).powi(2) + (self.samples[k].y - y).powi(2);
        match hint {
            Some(h) if 2 * window < n => (0..=2 * window)
                .map(|o| (h + n + o - window) % n)
                .min_by(|&a, &b| d2(a).total_cmp(&d2(b)))
                .expect("a window"),
            _ => (0..n)
                .min_by(|&a, &b| d2(a).total_cmp(&d2(b)))
                .expect("samples"),
        }
    }

    /// Signed distance of `(x, y)` from sample `k`, positive to the left of the direction of travel.
    pub fn lateral(&self, k: usize, x: f64, y: f64) -> f64 {
        let s = &self.samples[k];
        -(x - s.x) * s.heading.sin() + (y - s.y) * s.heading.cos()
    }

    /// The smallest radius of curvature of the centre line, metres.
    pub fn min_radius(&self) -> f64 {
        let n = self.samples.len();
        let step = 8;
        (0..n)
            .map(|k| {
                let (a, b) = (
                    self.samples[k].heading,
                    self.samples[(k + step) % n].heading,
                );
                let turn = (b - a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                (step as f64 * self.length / n as f64) / turn.abs().max(1e-9)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A built-in track by name (`oval`, `kidney`, `star`: the files of the repository's
    /// `tracks/` folder, compiled in), or else the track file at that path.
    pub fn named_or_file(name_or_path: &str) -> Result<Track, TrackError> {
        match BUILT_IN_TRACKS
            .iter()
            .find(|(name, _)| *name == name_or_path)
        {
            Some((name, text)) => Track::parse(text, &format!("built-in track {name}")),
            None => Track::load(Path::new(name_or_path)).map_err(|mut e| {
                if e.line == 0 {
                    e.problem = format!(
                        "{} (and it is not a built-in track: {})",
                        e.problem,
                        built_in_names()
                    );
                }
                e
            }),
        }
    }

    /// Reads and parses a track file.
    pub fn load(path: &Path) -> Result<Track, TrackError> {
        let name = path.display().to_string();
        let text = imitation::files::read_text_bounded(path, imitation::files::MAX_INPUT_BYTES)
            .map_err(|problem| TrackError {
                source_name: name.clone(),
                line: 0,
                problem,
            })?;
        Track::parse(&text, &name)
    }

    /// Parses the track format; `source_name` names the text in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<Track, TrackError> {
        let err = |line: usize, problem: String| TrackError {
            source_name: source_name.to_string(),
            line,
            problem,
        };
        // A byte-order mark (editors on Windows write one) is not part of the header.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()));
        match lines.next() {
            Some((_, HEADER)) => {}
            _ => return Err(err(1, format!("the first line must be `{HEADER}`"))),
        }
        let (mut name, mut width, mut colours) =
            (String::from("unnamed"), 10.0, Colours::default());
        let number = |line: usize,
                      field: &str,
                      text: &str,
                      ok: &dyn Fn(f64) -> bool,
                      range: &str|
         -> Result<f64, TrackError> {
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() && ok(v) => Ok(v),
                _ => Err(err(
                    line,
                    format!("field `{field}` must be a number {range}, found `{text}`"),
                )),
            }
        };
        let colour = |line: usize, field: &str, text: &str| -> Result<[u8; 3], TrackError> {
            let parts: Vec<&str> = text.split_whitespace().collect();
            let values: Option<Vec<u8>> = parts.iter().map(|p| p.parse::<u8>().ok()).collect();
            match values {
                Some(v) if v.len() == 3 => Ok([v[0], v[1], v[2]]),
                _ => Err(err(
                    line,
                    format!("field `{field}` must be three integers 0-255 (R G B), found `{text}`"),
                )),
            }
        };
        let mut in_points = false;
        let mut points = Vec::new();
        let mut last_line = 1;
        for (line, text) in lines {
            last_line = line;
            if text.is_empty() {
                continue;
            }
            if !in_points {
                if text == "---" {
                    in_points = true;
                    continue;
                }
                let Some((key, value)) = text.split_once('=') else {
                    return Err(err(
                        line,
                        format!("expected `key = value` or `---`, found `{text}`"),
                    ));
                };
                let (key, value) = (key.trim(), value.trim());
                match key {
                    "name" => name = value.to_string(),
                    "width" => width = number(line, "width", value, &|w| w > 0.0 && w <= 100.0, "in (0, 100]")?,
                    "road" => colours.road = colour(line, "road", value)?,
                    "kerb" => colours.kerb[0] = colour(line, "kerb", value)?,
                    "kerb2" => colours.kerb[1] = colour(line, "kerb2", value)?,
                    "space" => colours.space = colour(line, "space", value)?,
                    other => return Err(err(line, format!("unknown field `{other}` (expected name, width, road, kerb, kerb2 or space)"))),
                }
                continue;
            }
            let cells: Vec<&str> = text.split_whitespace().collect();
            if !(2..=5).contains(&cells.len()) {
                return Err(err(
                    line,
                    format!(
                        "a control point is `x y [width] [elevation] [bank]`, found {} fields",
                        cells.len()
                    ),
                ));
            }
            if points.len() == MAX_POINTS {
                return Err(err(
                    line,
                    format!("a track has at most {MAX_POINTS} control points"),
                ));
            }
            let extent = |v: f64| v.abs() <= MAX_EXTENT;
            let within = "in [-10000, 10000] (metres)";
            let get =
                |k: usize, field: &str, default: f64, ok: &dyn Fn(f64) -> bool, range: &str| {
                    match cells.get(k) {
                        Some(t) => number(line, field, t, ok, range),
                        None => Ok(default),
                    }
                };
            points.push(ControlPoint {
                x: get(0, "x", 0.0, &extent, within)?,
                y: get(1, "y", 0.0, &extent, within)?,
                width: get(2, "width", width, &|w| w > 0.0 && w <= 100.0, "in (0, 100]")?,
                elevation: get(
                    3,
                    "elevation",
                    0.0,
                    &|e| e.abs() <= 1_000.0,
                    "in [-1000, 1000]",
                )?,
                bank: get(4, "bank", 0.0, &|b| b.abs() < 60.0, "in (-60, 60) degrees")?,
            });
        }
        if !in_points {
            return Err(err(
                last_line,
                "missing the `---` line before the control points".into(),
            ));
        }
        Track::new(&name, points, colours).map_err(|p| err(last_line, p))
    }
}
