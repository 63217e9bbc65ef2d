//! SRTM `.hgt` tiles: 1201 x 1201 (3 arc-second) or 3601 x 3601 (1 arc-second) big-endian
//! int16 samples, rows from north to south, named after the south-west corner (`N38E041.hgt`),
//! -32768 where void. Samples sit on whole arc-seconds and a tile's edge rows and columns are
//! its neighbours' too.

use super::grid::{Grid, Placement, Sampling};

/// The void sample.
const VOID: i16 = -32768;

/// Reads the tile `bytes` of the file `name` into a grid, or says what is wrong with it.
pub fn read(name: &str, bytes: &[u8]) -> Result<Grid, String> {
    let (south, west) = south_west(name)?;
    let side = match bytes.len() {
        2_884_802 => 1201,
        25_934_402 => 3601,
        size => {
            return Err(format!(
                "{size} bytes: an SRTM tile has 2,884,802 (1201 x 1201, 3 arc-second) or 25,934,402 (3601 x 3601, 1 arc-second)"
            ));
        }
    };
    let samples = bytes
        .chunks_exact(2)
        .map(|pair| match i16::from_be_bytes([pair[0], pair[1]]) {
            VOID => f32::NAN,
            height => f32::from(height),
        })
        .collect();
    let step = 1.0 / f64::from(side - 1);
    let placement =
        Placement { first_lon_deg: west, first_lat_deg: south + 1.0, step_lon_deg: step, step_lat_deg: step };
    Grid::new(name.to_owned(), Sampling::Point, placement, (side as usize, side as usize), samples)
}

/// The south-west corner a tile's name gives, `(lat, lon)` degrees.
fn south_west(name: &str) -> Result<(f64, f64), String> {
    let bad = || "its name does not give the tile's south-west corner (like N38E041.hgt or S12W077.hgt)".to_owned();
    let upper = name.to_ascii_uppercase();
    let stem = upper.strip_suffix(".HGT").ok_or_else(bad)?;
    let bytes = stem.as_bytes();
    if bytes.len() != 7 || !bytes[1..3].iter().chain(&bytes[4..7]).all(u8::is_ascii_digit) {
        return Err(bad());
    }
    let number = |digits: &str| digits.parse::<f64>().map_err(|_| bad());
    let lat = match bytes[0] {
        b'N' => number(&stem[1..3])?,
        b'S' => -number(&stem[1..3])?,
        _ => return Err(bad()),
    };
    let lon = match bytes[3] {
        b'E' => number(&stem[4..7])?,
        b'W' => -number(&stem[4..7])?,
        _ => return Err(bad()),
    };
    if !(-90.0..90.0).contains(&lat) || !(-180.0..180.0).contains(&lon) {
        return Err(format!("its name puts the south-west corner at lat {lat}, lon {lon}: off the earth's tiles"));
    }
    Ok((lat, lon))
}
