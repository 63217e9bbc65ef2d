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
        let mut encoder = TiffEncoder::new(&mut file).expect("an encoder").with_compression(self.compression.clone());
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
