//! ROS map_server maps: a YAML file and a PGM (P5/P2) or PNG image (docs/interfaces.md).

use super::error::LoadError;
use foresight_core::grid::{CellState, OccupancyGrid};
use nalgebra::Point2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The keys of `map.yaml`, all optional at parse time so a missing one is reported by name.
#[derive(Debug, Deserialize)]
struct RawMapYaml {
    image: Option<String>,
    resolution: Option<serde_norway::Value>,
    origin: Option<Vec<serde_norway::Value>>,
    negate: Option<serde_norway::Value>,
    occupied_thresh: Option<serde_norway::Value>,
    free_thresh: Option<serde_norway::Value>,
    mode: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Trinary,
    Scale,
    Raw,
}

/// The validated contents of `map.yaml`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMetadata {
    pub image: PathBuf,
    pub resolution: f64,
    pub origin: Point2<f64>,
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    mode: Mode,
}

fn number(path: &Path, key: &str, v: &serde_norway::Value) -> Result<f64, LoadError> {
    match v {
        serde_norway::Value::Number(n) => {
            n.as_f64().ok_or_else(|| LoadError::invalid(path, format!("`{key}` is not a number")))
        }
        other => Err(LoadError::invalid(path, format!("`{key}` must be a number, got {other:?}"))),
    }
}

fn required<'a, T>(path: &Path, key: &str, v: &'a Option<T>) -> Result<&'a T, LoadError> {
    v.as_ref().ok_or_else(|| LoadError::invalid(path, format!("missing key `{key}`")))
}

/// Parses and validates `map.yaml`; the image path is resolved relative to the YAML file.
pub fn parse_map_yaml(path: &Path, text: &str) -> Result<MapMetadata, LoadError> {
    check_nesting(path, text, FileLimits::default().max_nesting)?;
    let raw: RawMapYaml =
        serde_norway::from_str(text).map_err(|e| LoadError::invalid(path, format!("malformed YAML: {e}")))?;
    let image = required(path, "image", &raw.image)?;
    let resolution = number(path, "resolution", required(path, "resolution", &raw.resolution)?)?;
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(LoadError::invalid(path, format!("`resolution` must be positive, got {resolution}")));
    }
    let origin = required(path, "origin", &raw.origin)?;
    if origin.len() != 3 {
        return Err(LoadError::invalid(path, format!("`origin` must be [x, y, yaw], got {} values", origin.len())));
    }
    let o: Vec<f64> = origin.iter().map(|v| number(path, "origin", v)).collect::<Result<_, _>>()?;
    if o.iter().any(|v| !v.is_finite()) {
        return Err(LoadError::invalid(path, "`origin` must be finite"));
    }
    if o[2] != 0.0 {
        return Err(LoadError::invalid(
            path,
            format!("`origin` yaw {} is not supported: rotate the map image so yaw is 0", o[2]),
        ));
    }
    let negate = match raw.negate.as_ref().map(|v| number(path, "negate", v)).transpose()? {
        None | Some(0.0) => false,
        Some(1.0) => true,
        Some(v) => return Err(LoadError::invalid(path, format!("`negate` must be 0 or 1, got {v}"))),
    };
    let occupied_thresh = number(path, "occupied_thresh", required(path, "occupied_thresh", &raw.occupied_thresh)?)?;
    let free_thresh = number(path, "free_thresh", required(path, "free_thresh", &raw.free_thresh)?)?;
    for (k, v) in [("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(LoadError::invalid(path, format!("`{k}` must be in [0, 1], got {v}")));
        }
    }
    if free_thresh >= occupied_thresh {
        return Err(LoadError::invalid(
            path,
            format!("`free_thresh` ({free_thresh}) must be below `occupied_thresh` ({occupied_thresh})"),
        ));
    }
    let mode = match raw.mode.as_deref() {
        None | Some("trinary") => Mode::Trinary,
        Some("scale") => Mode::Scale,
        Some("raw") => Mode::Raw,
        Some(m) => return Err(LoadError::invalid(path, format!("`mode` must be trinary, scale or raw, got `{m}`"))),
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(MapMetadata {
        image: dir.join(image),
        resolution,
        origin: Point2::new(o[0], o[1]),
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// Classifies one pixel as map_server does: occupancy p = (255 − v)/255 (v/255 when
/// negated); occupied above `occupied_thresh`, free below `free_thresh`, else unknown.
/// A fully transparent pixel is unknown.
fn classify(meta: &MapMetadata, value: u8, alpha: u8) -> CellState {
    if alpha == 0 {
        return CellState::Unknown;
    }
    let p = if meta.mode == Mode::Raw {
        if value > 100 {
            return CellState::Unknown;
        }
        value as f64 / 100.0
    } else if meta.negate {
        value as f64 / 255.0
    } else {
        (255.0 - value as f64) / 255.0
    };
    if p > meta.occupied_thresh {
        CellState::Occupied
    } else if p < meta.free_thresh {
        CellState::Free
    } else {
        CellState::Unknown
    }
}

/// Bounds on what a scenario's files may ask for, checked before the work is done
/// (`[scenario] max_cells`, `max_objects` in the service's config).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FileLimits {
    /// Map cells (image width × height), checked from the image header before decoding.
    pub max_cells: u64,
    /// Objects in `objects.yaml`.
    pub max_objects: usize,
    /// Nesting of YAML blocks and flow collections in `map.yaml` and `objects.yaml`.
    pub max_nesting: usize,
    /// The finest map resolution, metres per cell.
    pub min_resolution_m: f64,
    /// The largest file read, bytes.
    pub max_file_bytes: u64,
}

impl Default for FileLimits {
    fn default() -> Self {
        Self {
            max_cells: 25_000_000,
            max_objects: 10_000,
            max_nesting: 32,
            min_resolution_m: 0.001,
            max_file_bytes: 256 * 1024 * 1024,
        }
    }
}

/// The deepest nesting of a YAML text, from indentation and flow brackets: a bound
/// checked before the parser sees the text (whose work grows with the depth).
pub(crate) fn yaml_nesting(text: &str) -> usize {
    let mut deepest = 0;
    for line in text.lines() {
        let content = line.trim_start_matches([' ', '-']);
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        // Each block level indents by at least one column (or a `- ` per level).
        let indent = line.len() - content.len();
        let mut depth = indent / 2 + 1;
        let mut flow = 0usize;
        let mut quote: Option<char> = None;
        for c in content.chars() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '#') => break,
                (None, '[' | '{') => {
                    flow += 1;
                    depth = depth.max(indent / 2 + 1 + flow);
                }
                (None, ']' | '}') => flow = flow.saturating_sub(1),
                _ => {}
            }
        }
        deepest = deepest.max(depth);
    }
    deepest
}

/// Rejects YAML nested deeper than `max`, naming the file.
pub(crate) fn check_nesting(path: &Path, text: &str, max: usize) -> Result<(), LoadError> {
    let depth = yaml_nesting(text);
    if depth > max {
        return Err(LoadError::invalid(path, format!("nested {depth} levels deep (at most {max})")));
    }
    Ok(())
}

/// Decodes the map image into cell states in map order (bottom row first).
pub fn decode_image(meta: &MapMetadata, bytes: &[u8]) -> Result<(usize, usize, Vec<CellState>), LoadError> {
    decode_image_within(meta, bytes, &FileLimits::default())
}

/// [`decode_image`] within `limits`: the header's dimensions are checked before any
/// pixel is decoded.
pub fn decode_image_within(
    meta: &MapMetadata,
    bytes: &[u8],
    limits: &FileLimits,
) -> Result<(usize, usize, Vec<CellState>), LoadError> {
    let unreadable =
        |e: image::ImageError| LoadError::invalid(&meta.image, format!("not a readable PGM/PNG image: {e}"));
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| LoadError::invalid(&meta.image, format!("not a readable PGM/PNG image: {e}")))?;
    let (w, h) = reader.into_dimensions().map_err(unreadable)?;
    let cells = u64::from(w) * u64::from(h);
    if cells > limits.max_cells {
        return Err(LoadError::invalid(
            &meta.image,
            format!("{w} × {h} = {cells} cells is more than the limit of {} (`scenario.max_cells`)", limits.max_cells),
        ));
    }
    if meta.resolution < limits.min_resolution_m {
        return Err(LoadError::invalid(
            &meta.image,
            format!("resolution {} m is finer than the limit of {} m", meta.resolution, limits.min_resolution_m),
        ));
    }
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| LoadError::invalid(&meta.image, format!("not a readable PGM/PNG image: {e}")))?;
    let mut image_limits = image::Limits::default();
    image_limits.max_image_width = Some(w);
    image_limits.max_image_height = Some(h);
    // RGBA16 is the widest pixel the decoders produce; twice for the conversion.
    image_limits.max_alloc = Some(cells.saturating_mul(8 * 2).max(1 << 20));
    reader.limits(image_limits);
    let img = reader.decode().map_err(unreadable)?;
    let la = img.to_luma_alpha8();
    let (w, h) = (la.width() as usize, la.height() as usize);
    if w == 0 || h == 0 {
        return Err(LoadError::invalid(&meta.image, "image is empty"));
    }
    let mut states = Vec::with_capacity(w * h);
    // map_server: the first image row is the top of the map (largest y).
    for row in (0..h).rev() {
        for col in 0..w {
            let px = la.get_pixel(col as u32, row as u32);
            states.push(classify(meta, px[0], px[1]));
        }
    }
    Ok((w, h, states))
}

/// Builds the grid from already-read metadata and image bytes (also used for embedded maps).
pub fn grid_from_parts(meta: &MapMetadata, image: &[u8], inflation_radius: f64) -> Result<OccupancyGrid, LoadError> {
    grid_within(meta, image, inflation_radius, &FileLimits::default())
}

/// [`grid_from_parts`] within `limits`.
pub(crate) fn grid_within(
    meta: &MapMetadata,
    image: &[u8],
    inflation_radius: f64,
    limits: &FileLimits,
) -> Result<OccupancyGrid, LoadError> {
    let (w, h, states) = decode_image_within(meta, image, limits)?;
    OccupancyGrid::new(w, h, meta.resolution, meta.origin, &states, inflation_radius)
        .map_err(|e| LoadError::invalid(&meta.image, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(negate: bool) -> MapMetadata {
        parse_map_yaml(
            Path::new("m.yaml"),
            &format!("image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: {}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", negate as u8),
        )
        .unwrap()
    }

    #[test]
    fn an_image_header_claiming_too_many_cells_is_refused_before_decoding() {
        // 100,000 × 100,000 pixels claimed, 16 bytes present: refused from the header.
        let mut pgm = b"P5\n100000 100000\n255\n".to_vec();
        pgm.extend([0u8; 16]);
        let e = decode_image(&meta(false), &pgm).unwrap_err().to_string();
        assert!(e.contains("10000000000 cells") && e.contains("scenario.max_cells") && e.contains("m.pgm"), "{e}");
        // A small image within a small limit is fine, and over it is refused.
        let small = b"P2\n3 2\n255\n0 0 254\n0 0 0\n";
        let limits = FileLimits { max_cells: 6, ..FileLimits::default() };
        assert!(decode_image_within(&meta(false), small, &limits).is_ok());
        let limits = FileLimits { max_cells: 5, ..FileLimits::default() };
        assert!(decode_image_within(&meta(false), small, &limits).is_err());
    }

    #[test]
    fn a_resolution_finer_than_the_limit_is_refused() {
        let text =
            "image: m.pgm\nresolution: 1e-9\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let m = parse_map_yaml(Path::new("m.yaml"), text).unwrap();
        let small = b"P2\n3 2\n255\n0 0 254\n0 0 0\n";
        let e = grid_from_parts(&m, small, 0.3).unwrap_err().to_string();
        assert!(e.contains("resolution 0.000000001 m is finer than the limit of 0.001 m"), "{e}");
    }

    #[test]
    fn nesting_is_measured_and_bounded() {
        assert_eq!(yaml_nesting("a: 1\nb: [1, 2]\n"), 2);
        assert_eq!(yaml_nesting("objects:\n  - id: a\n    size: {width: 1, depth: 1}\n"), 4);
        assert_eq!(yaml_nesting("s: \"[[[[\" # [[[[\n"), 1);
        let deep = format!("image: {}{}", "[".repeat(100_000), "]".repeat(100_000));
        let e = parse_map_yaml(Path::new("m.yaml"), &deep).unwrap_err().to_string();
        assert!(e.contains("m.yaml") && e.contains("nested 100001 levels deep (at most 32)"), "{e}");
    }

    #[test]
    fn single_free_cell_lands_where_map_server_puts_it() {
        // 3×2 ASCII PGM, all occupied (0) but the top-right pixel (254 = free).
        // Top image row = largest y, so that free cell is col 2, row 1 (map order):
        // centre x = -1 + 2.5·0.5 = 0.25, y = 2 + 1.5·0.5 = 2.75.
        let pgm = b"P2\n3 2\n255\n0 0 254\n0 0 0\n";
        let g = grid_from_parts(&meta(false), pgm, 0.0).unwrap();
        let free: Vec<_> = g.free_cells().collect();
        assert_eq!(free.len(), 1);
        assert_eq!(g.center(free[0]), Point2::new(0.25, 2.75));
        // Negated: 0 is free (p = 0), 254 occupied.
        let g = grid_from_parts(&meta(true), pgm, 0.0).unwrap();
        assert_eq!(g.free_count(), 5);
        assert!(!g.is_free(g.cell(2, 1)));
    }

    #[test]
    fn thresholds_and_unknown() {
        let m = meta(false);
        assert_eq!(classify(&m, 254, 255), CellState::Free);
        assert_eq!(classify(&m, 0, 255), CellState::Occupied);
        assert_eq!(classify(&m, 205, 255), CellState::Unknown);
        assert_eq!(classify(&m, 254, 0), CellState::Unknown);
    }

    #[test]
    fn binary_pgm_and_truncated_image() {
        let mut p5 = b"P5\n2 2\n255\n".to_vec();
        p5.extend([254, 0, 0, 254]);
        let g = grid_from_parts(&meta(false), &p5, 0.0).unwrap();
        assert!(g.is_free(g.cell(0, 1)) && g.is_free(g.cell(1, 0)));
        p5.truncate(p5.len() - 2);
        let e = grid_from_parts(&meta(false), &p5, 0.0).unwrap_err().to_string();
        assert!(e.contains("m.pgm"), "{e}");
    }

    #[test]
    fn bad_yaml_names_the_key() {
        let check = |text: &str, want: &str| {
            let e = parse_map_yaml(Path::new("dir/map.yaml"), text).unwrap_err().to_string();
            assert!(e.contains("dir/map.yaml") && e.contains(want), "{e} should mention {want}");
        };
        let ok = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n";
        assert!(parse_map_yaml(Path::new("map.yaml"), ok).is_ok());
        check(&ok.replace("image: m.pgm\n", ""), "`image`");
        check(&ok.replace("0.05", "-1"), "`resolution`");
        check(&ok.replace("0.05", "abc"), "`resolution`");
        check(&ok.replace("0.65", "1.5"), "`occupied_thresh`");
        check(&ok.replace("0.2\n", "0.7\n"), "`free_thresh`");
        check(&ok.replace("[0, 0, 0]", "[0, 0]"), "`origin`");
        check("image: [unclosed", "malformed YAML");
    }
}
