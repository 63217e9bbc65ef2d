//! Numerical weather prediction output in GRIB2, read into the model's profile at a point.
//!
//! Outside the ballistics core: [`scan`] walks the file's messages and sections, checking every
//! size it declares before anything is allocated for it; [`product`] says what each field is;
//! [`grid`] finds the point in the regular latitude/longitude grid or the Lambert conformal grid;
//! [`decode`] unpacks a field's values at the four grid points around it (with the `grib` crate);
//! [`profile`] chooses the fields and assembles the levels.

pub mod decode;
pub mod grid;
pub mod product;
pub mod profile;
pub mod scan;
pub mod time;

pub use profile::{Neighbour, Plan, Profile, ProfileLevel, SkippedLevel, Source, plan};

/// Why a file gives no profile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ForecastError {
    /// The body is not GRIB2 (GRIB1 included).
    NotGrib(String),
    /// The file ends before what it declares.
    Truncated(String),
    /// A section or a size is inconsistent.
    Malformed(String),
    /// A declared size is over the server's bounds.
    TooLarge(String),
    /// A grid or an encoding the server does not read.
    Unsupported(String),
    /// A field the profile needs is missing.
    Missing(String),
    /// A field the profile needs cannot be unpacked.
    Undecodable(String),
    /// The point is outside the grid.
    Outside(String),
    /// The valid time is missing or not one the file has.
    ValidTime(String),
}

impl ForecastError {
    /// What is wrong, in words.
    pub fn detail(&self) -> String {
        match self {
            Self::NotGrib(detail) => format!("not a GRIB2 file: {detail}"),
            Self::Truncated(detail) => format!("the GRIB2 file is truncated: {detail}"),
            Self::Malformed(detail) => format!("the GRIB2 file is malformed: {detail}"),
            Self::TooLarge(detail) => format!("the GRIB2 file declares more than the server reads: {detail}"),
            Self::Unsupported(detail) => format!("the GRIB2 file uses what the server does not read: {detail}"),
            Self::Missing(detail) | Self::Outside(detail) | Self::ValidTime(detail) => detail.clone(),
            Self::Undecodable(detail) => format!("a field the profile needs cannot be decoded: {detail}"),
        }
    }
}
