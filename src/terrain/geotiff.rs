//! GeoTIFF elevation models in geographic coordinates (EPSG:4326), read with the `tiff` crate:
//! one band of int16, uint16 or float32 samples, in strips or tiles, uncompressed, LZW or
//! deflate. The georeferencing comes from the file's ModelPixelScale, ModelTiepoint and
//! GeoKeyDirectory tags, the void value from GDAL's nodata tag.

use std::io::Cursor;

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

use super::grid::{Grid, Placement, Sampling};

/// GeoKey: the model type (1 projected, 2 geographic, 3 geocentric).
const GT_MODEL_TYPE: u16 = 1024;
/// GeoKey: the raster type (1 PixelIsArea, 2 PixelIsPoint).
const GT_RASTER_TYPE: u16 = 1025;
/// GeoKey: the geographic coordinate reference system's EPSG code.
const GEOGRAPHIC_TYPE: u16 = 2048;
/// GeoKey: the projected coordinate reference system's EPSG code.
const PROJECTED_CS_TYPE: u16 = 3072;
/// GeoKey: the unit of angles (EPSG 9102 is the degree).
const GEOG_ANGULAR_UNITS: u16 = 2054;
/// EPSG's code of the unit degree.
const DEGREE: u16 = 9102;

/// Compression schemes read: none, LZW, and deflate (Adobe's and the old code).
const COMPRESSIONS: [(u16, &str); 4] = [(1, "none"), (5, "LZW"), (8, "deflate"), (32946, "deflate")];

/// Reads the GeoTIFF `bytes` of the file `name` into a grid, or says what is wrong with it.
/// `max_bytes` bounds the decoded samples.
pub fn read(name: &str, bytes: &[u8], max_bytes: usize) -> Result<Grid, String> {
    let tiff = |error: tiff::TiffError| format!("not a readable TIFF: {error}");
    let mut limits = Limits::default();
    limits.decoding_buffer_size = max_bytes;
    let mut decoder = Decoder::new(Cursor::new(bytes)).map_err(tiff)?.with_limits(limits);
    let (width, height) = decoder.dimensions().map_err(tiff)?;
    let (width, height) = (width as usize, height as usize);
    let needed = width.saturating_mul(height).saturating_mul(size_of::<f32>());
    if needed > max_bytes {
        return Err(format!(
            "its {width} x {height} samples need {needed} bytes in memory, more than the {max_bytes} bytes left of --terrain-max-bytes"
        ));
    }
    let band_count = decoder.find_tag_unsigned::<u16>(Tag::SamplesPerPixel).map_err(tiff)?.unwrap_or(1);
    if band_count != 1 {
        return Err(format!("{band_count} samples per pixel: an elevation model has one band"));
    }
    let compression = decoder.find_tag_unsigned::<u16>(Tag::Compression).map_err(tiff)?.unwrap_or(1);
    if !COMPRESSIONS.iter().any(|&(code, _)| code == compression) {
        return Err(format!("compression {compression} is not supported (only none, LZW and deflate)"));
    }
    let keys = geo_keys(&mut decoder)?;
    let sampling = georeferenced_as_epsg_4326(&keys)?;
    let placement = placement(&mut decoder, sampling)?;
    let nodata = nodata(&mut decoder)?;
    let samples = match decoder.read_image().map_err(|error| format!("cannot decode its samples: {error}"))? {
        DecodingResult::I16(values) => values.into_iter().map(f32::from).collect::<Vec<_>>(),
        DecodingResult::U16(values) => values.into_iter().map(f32::from).collect(),
        DecodingResult::F32(values) => values,
        other => return Err(format!("{} samples are not supported (only int16, uint16 and float32)", kind(&other))),
    };
    let samples = samples
        .into_iter()
        .map(|value| {
            if nodata.is_some_and(|void| f64::from(value) == void || value == void as f32) || !value.is_finite() {
                f32::NAN
            } else {
                value
            }
        })
        .collect();
    Grid::new(name.to_owned(), sampling, placement, (width, height), samples)
}

/// The sample type's name.
fn kind(result: &DecodingResult) -> &'static str {
    match result {
        DecodingResult::U8(_) => "uint8",
        DecodingResult::U16(_) => "uint16",
        DecodingResult::U32(_) => "uint32",
        DecodingResult::U64(_) => "uint64",
        DecodingResult::F16(_) => "float16",
        DecodingResult::F32(_) => "float32",
        DecodingResult::F64(_) => "float64",
        DecodingResult::I8(_) => "int8",
        DecodingResult::I16(_) => "int16",
        DecodingResult::I32(_) => "int32",
        DecodingResult::I64(_) => "int64",
    }
}

/// The GeoKeys given as short values in the directory: `(key, value)`.
fn geo_keys(decoder: &mut Decoder<Cursor<&[u8]>>) -> Result<Vec<(u16, u16)>, String> {
    let directory = decoder
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(|error| format!("its GeoKeyDirectory tag does not read: {error}"))?
        .ok_or("no GeoKeyDirectory tag: not a GeoTIFF, so not known to be EPSG:4326")?
        .into_u16_vec()
        .map_err(|error| format!("its GeoKeyDirectory tag is not a list of shorts: {error}"))?;
    let count = directory.get(3).copied().ok_or("its GeoKeyDirectory tag is shorter than its header")?;
    let entries = directory.get(4..).unwrap_or_default();
    if entries.len() < usize::from(count) * 4 {
        return Err(format!("its GeoKeyDirectory declares {count} keys but holds {}", entries.len() / 4));
    }
    // A key whose value is stored in another tag (location not 0) is not a short we need.
    Ok(entries.chunks_exact(4).take(usize::from(count)).filter(|e| e[1] == 0).map(|e| (e[0], e[3])).collect())
}

/// The raster type, when the keys say EPSG:4326 in degrees; otherwise what they say instead.
fn georeferenced_as_epsg_4326(keys: &[(u16, u16)]) -> Result<Sampling, String> {
    let key = |id: u16| keys.iter().find(|(k, _)| *k == id).map(|&(_, v)| v);
    if let Some(projected) = key(PROJECTED_CS_TYPE) {
        return Err(format!(
            "it is projected (ProjectedCSTypeGeoKey {projected}); only EPSG:4326 (latitude and longitude on WGS84) is read"
        ));
    }
    match key(GT_MODEL_TYPE) {
        None | Some(2) => {}
        Some(model) => return Err(format!("its model type is {model}, not geographic (2); only EPSG:4326 is read")),
    }
    match key(GEOGRAPHIC_TYPE) {
        Some(4326) => {}
        Some(other) => return Err(format!("its geographic CRS is EPSG:{other}, not EPSG:4326")),
        None => {
            return Err("its GeoKeys name no geographic CRS (GeographicTypeGeoKey): not known to be EPSG:4326".into());
        }
    }
    match key(GEOG_ANGULAR_UNITS) {
        None | Some(DEGREE) => {}
        Some(unit) => return Err(format!("its angular unit is EPSG:{unit}, not the degree (9102)")),
    }
    match key(GT_RASTER_TYPE) {
        None | Some(1) => Ok(Sampling::Area),
        Some(2) => Ok(Sampling::Point),
        Some(other) => Err(format!("its raster type is {other}, neither PixelIsArea (1) nor PixelIsPoint (2)")),
    }
}

/// The first sample's place and the cell size, from ModelPixelScale and ModelTiepoint.
fn placement(decoder: &mut Decoder<Cursor<&[u8]>>, sampling: Sampling) -> Result<Placement, String> {
    let mut doubles = |tag: Tag, name: &str| -> Result<Option<Vec<f64>>, String> {
        decoder
            .find_tag(tag)
            .map_err(|error| format!("its {name} tag does not read: {error}"))?
            .map(|value| {
                value.into_f64_vec().map_err(|error| format!("its {name} tag is not a list of numbers: {error}"))
            })
            .transpose()
    };
    let scale = doubles(Tag::ModelPixelScaleTag, "ModelPixelScale")?;
    let tiepoint = doubles(Tag::ModelTiepointTag, "ModelTiepoint")?;
    let (Some(scale), Some(tiepoint)) = (scale, tiepoint) else {
        return Err("no ModelPixelScale and ModelTiepoint tags: the grid is not placed on the earth (a ModelTransformation is not read)".into());
    };
    let ([sx, sy, ..], [i, j, _, x, y, ..]) = (scale.as_slice(), tiepoint.as_slice()) else {
        return Err(format!(
            "ModelPixelScale has {} values and ModelTiepoint {}: at least 2 and 6 are needed",
            scale.len(),
            tiepoint.len()
        ));
    };
    // The raster point (i, j) is at (x, y). A PixelIsArea cell's sample is at its centre,
    // half a cell into the raster; a PixelIsPoint sample is on its raster point.
    let centre = match sampling {
        Sampling::Area => 0.5,
        Sampling::Point => 0.0,
    };
    Ok(Placement {
        first_lon_deg: x + (centre - i) * sx,
        first_lat_deg: y - (centre - j) * sy,
        step_lon_deg: *sx,
        step_lat_deg: *sy,
    })
}

/// GDAL's nodata value (tag 42113, ASCII), if the file gives one.
fn nodata(decoder: &mut Decoder<Cursor<&[u8]>>) -> Result<Option<f64>, String> {
    let Some(value) =
        decoder.find_tag(Tag::GdalNodata).map_err(|error| format!("its nodata tag does not read: {error}"))?
    else {
        return Ok(None);
    };
    let text = value.into_string().map_err(|error| format!("its nodata tag is not text: {error}"))?;
    let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
    text.parse::<f64>().map(Some).map_err(|_| format!("its nodata tag {text:?} is not a number"))
}
