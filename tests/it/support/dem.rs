//! Elevation models the tests write: SRTM `.hgt` tiles and GeoTIFFs with chosen tags, in a
//! temporary directory of their own.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use tiff::encoder::{Compression, DeflateLevel, TiffEncoder, colortype};
use tiff::tags::Tag;

/// A fresh directory under the target's temporary directory, named for the test.
pub fn directory(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("terrain").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
}

/// The real models of `tests/data/terrain/`.
pub fn real(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain").join(name)
}

/// Writes a tile of `side` x `side` samples (1201 or 3601), `height(row, column)` each.
pub fn hgt(dir: &Path, name: &str, side: usize, height: impl Fn(usize, usize) -> i16) -> PathBuf {
    let mut bytes = Vec::with_capacity(side * side * 2);
    for row in 0..side {
        for column in 0..side {
            bytes.extend_from_slice(&height(row, column).to_be_bytes());
        }
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("the tile is written");
    path
}

/// Samples of one of the three types read.
pub enum Samples {
    I16(Vec<i16>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

/// A GeoTIFF to write: its samples and its tags.
pub struct GeoTiff {
    pub width: u32,
    pub height: u32,
    pub samples: Samples,
    /// Cell size, degrees (ModelPixelScale x, y).
    pub scale: (f64, f64),
    /// ModelTiepoint: raster (i, j) at (lon, lat).
    pub tiepoint: (f64, f64, f64, f64),
    /// The GeoKeys, `(key, value)` as shorts in the directory.
    pub keys: Vec<(u16, u16)>,
    pub nodata: Option<String>,
    pub compression: Compression,
}

/// GeoKeys of EPSG:4326 with a raster type (1 PixelIsArea, 2 PixelIsPoint).
pub fn epsg_4326(raster_type: u16) -> Vec<(u16, u16)> {
    vec![(1024, 2), (1025, raster_type), (2048, 4326), (2054, 9102)]
}

impl GeoTiff {
    /// A float32 PixelIsArea model of `width` x `height` cells of `cell` degrees, its
    /// north-west corner at (`west`, `north`), `height(row, column)` each.
    pub fn area(
        (width, height): (u32, u32),
        cell: f64,
        (west, north): (f64, f64),
        sample: impl Fn(u32, u32) -> f32,
    ) -> Self {
        let samples = (0..height).flat_map(|r| (0..width).map(move |c| (r, c))).map(|(r, c)| sample(r, c)).collect();
        Self {
            width,
            height,
            samples: Samples::F32(samples),
            scale: (cell, cell),
            tiepoint: (0.0, 0.0, west, north),
            keys: epsg_4326(1),
            nodata: None,
            compression: Compression::Deflate(DeflateLevel::Fast),
        }
    }

    /// The file's bytes.
    pub fn bytes(&self) -> Vec<u8> {
        let mut file = Cursor::new(Vec::new());
        let mut encoder = TiffEncoder::new(&mut file).expect("an encoder").with_compression(self.compression);
        let mut directory = vec![1_u16, 1, 0, self.keys.len() as u16];
        for &(key, value) in &self.keys {
            directory.extend_from_slice(&[key, 0, 1, value]);
        }
        let (i, j, x, y) = self.tiepoint;
        macro_rules! write {
            ($colortype:ty, $data:expr) => {{
                let mut image = encoder.new_image::<$colortype>(self.width, self.height).expect("an image");
                let tags = image.encoder();
                tags.write_tag(Tag::ModelPixelScaleTag, &[self.scale.0, self.scale.1, 0.0][..]).expect("scale");
                tags.write_tag(Tag::ModelTiepointTag, &[i, j, 0.0, x, y, 0.0][..]).expect("tiepoint");
                tags.write_tag(Tag::GeoKeyDirectoryTag, &directory[..]).expect("keys");
                if let Some(nodata) = &self.nodata {
                    tags.write_tag(Tag::GdalNodata, nodata.as_str()).expect("nodata");
                }
                image.rows_per_strip(7).expect("strips");
                image.write_data($data).expect("the samples");
            }};
        }
        match &self.samples {
            Samples::I16(data) => write!(colortype::GrayI16, data),
            Samples::U16(data) => write!(colortype::Gray16, data),
            Samples::F32(data) => write!(colortype::Gray32Float, data),
        }
        file.into_inner()
    }

    /// Writes the file `name` in `dir`.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, self.bytes()).expect("the GeoTIFF is written");
        path
    }
}

/// An uncompressed little-endian GeoTIFF of int16 samples in square tiles of `tile` samples
/// (the `tiff` crate's encoder writes strips only), PixelIsArea in EPSG:4326, its north-west
/// corner at (`west`, `north`), cells of `cell` degrees, `height(row, column)` each.
pub fn tiled(
    (width, height): (u32, u32),
    tile: u32,
    cell: f64,
    (west, north): (f64, f64),
    sample: impl Fn(u32, u32) -> i16,
) -> Vec<u8> {
    let (across, down) = (width.div_ceil(tile), height.div_ceil(tile));
    let tile_bytes = tile * tile * 2;
    let mut data = Vec::new();
    for tile_row in 0..down {
        for tile_column in 0..across {
            for r in 0..tile {
                for c in 0..tile {
                    let (row, column) = (tile_row * tile + r, tile_column * tile + c);
                    let value = if row < height && column < width { sample(row, column) } else { 0 };
                    data.extend_from_slice(&value.to_le_bytes());
                }
            }
        }
    }
    let tiles = across * down;
    let keys: Vec<u16> =
        [[1, 1, 0, 4], [1024, 0, 1, 2], [1025, 0, 1, 1], [2048, 0, 1, 4326], [2054, 0, 1, 9102]].concat();
    // Layout: header, the tiles' data, the out-of-line values, the directory.
    let mut out = b"II*\0".to_vec();
    let data_at = 8_u32;
    out.extend_from_slice(&0_u32.to_le_bytes()); // the directory's offset, set below
    out.extend_from_slice(&data);
    let mut extra = |bytes: Vec<u8>| {
        let at = out.len() as u32;
        out.extend_from_slice(&bytes);
        at
    };
    let offsets = extra((0..tiles).flat_map(|i| (data_at + i * tile_bytes).to_le_bytes()).collect());
    let counts = extra((0..tiles).flat_map(|_| tile_bytes.to_le_bytes()).collect());
    let scale = extra([cell, cell, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect());
    let tiepoint = extra([0.0, 0.0, 0.0, west, north, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect());
    let geokeys = extra(keys.iter().flat_map(|v| v.to_le_bytes()).collect());
    // (tag, type, count, value or offset): types 3 short, 4 long, 12 double.
    let entries: [(u16, u16, u32, u32); 15] = [
        (256, 4, 1, width),
        (257, 4, 1, height),
        (258, 3, 1, 16),
        (259, 3, 1, 1),
        (262, 3, 1, 1),
        (277, 3, 1, 1),
        (284, 3, 1, 1),
        (322, 4, 1, tile),
        (323, 4, 1, tile),
        (324, 4, tiles, offsets),
        (325, 4, tiles, counts),
        (339, 3, 1, 2),
        (33550, 12, 3, scale),
        (33922, 12, 6, tiepoint),
        (34735, 3, keys.len() as u32, geokeys),
    ];
    let directory = out.len() as u32;
    out[4..8].copy_from_slice(&directory.to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    for (tag, kind, count, value) in entries {
        out.extend_from_slice(&tag.to_le_bytes());
        out.extend_from_slice(&kind.to_le_bytes());
        out.extend_from_slice(&count.to_le_bytes());
        // A single long or short fits in the entry (a short in its first two bytes, little-endian).
        out.extend_from_slice(&value.to_le_bytes());
    }
    out.extend_from_slice(&0_u32.to_le_bytes());
    out
}
