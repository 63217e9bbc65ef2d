//! The walk over a GRIB2 file's messages and sections, before anything is decoded: every length
//! the file declares is checked against the bytes there are and against [`MAX_MESSAGES`],
//! [`MAX_FIELDS`] and [`MAX_POINTS`], so nothing is allocated from a size that was not checked.
//!
//! A message is section 0 (`GRIB`, the discipline, edition 2, the total length), section 1
//! (identification), then repeats of sections 2 to 7 (a section 3, 4, 5 or 6 holds until the
//! next of its number; every section 7 closes one field), and `7777`. Each field is told as the
//! byte ranges of the sections that describe it.

use std::ops::Range;

use super::ForecastError;

/// Most messages a file may hold.
pub const MAX_MESSAGES: usize = 10_000;
/// Most fields (data sections) a file may hold, over all its messages.
pub const MAX_FIELDS: usize = 100_000;
/// Most grid points one field may declare.
pub const MAX_POINTS: usize = 16_000_000;

/// One field of a file: the ranges of the sections that describe it and its data.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldSections {
    /// The message, counted from 1.
    pub message: usize,
    /// Section 0's discipline (0: meteorological products).
    pub discipline: u8,
    /// Section 1: the centre and the reference time.
    pub identification: Range<usize>,
    /// Section 3: the grid.
    pub grid: Range<usize>,
    /// Section 4: the product (parameter, level, time).
    pub product: Range<usize>,
    /// Section 5: the packing.
    pub representation: Range<usize>,
    /// Section 6: the bitmap (its indicator 254 already resolved to the earlier bitmap).
    pub bitmap: Range<usize>,
    /// Section 7: the packed values.
    pub data: Range<usize>,
    /// Section 3's number of grid points (at most [`MAX_POINTS`]).
    pub points: usize,
}

/// The fields of `bytes`, a GRIB2 file, or what is wrong with it.
pub fn fields(bytes: &[u8]) -> Result<Vec<FieldSections>, ForecastError> {
    let mut fields = Vec::new();
    let mut start = 0;
    let mut message = 0;
    while start < bytes.len() {
        // Padding between messages (some writers add zeros or newlines) is skipped.
        let Some(offset) = find_magic(&bytes[start..]) else {
            if message == 0 {
                return Err(ForecastError::NotGrib("the body does not start with the GRIB magic".into()));
            }
            break;
        };
        start += offset;
        message += 1;
        if message > MAX_MESSAGES {
            return Err(ForecastError::Malformed(format!("the file holds more than {MAX_MESSAGES} messages")));
        }
        start = walk_message(bytes, start, message, &mut fields)?;
    }
    if fields.is_empty() {
        return Err(ForecastError::Malformed("the file holds no field".into()));
    }
    Ok(fields)
}

/// The offset of the next `GRIB` in `bytes`, if any.
fn find_magic(bytes: &[u8]) -> Option<usize> {
    bytes.windows(4).position(|window| window == b"GRIB")
}

/// The big-endian unsigned integer of `bytes[at..at + n]`, if it is there.
pub fn unsigned(bytes: &[u8], at: usize, n: usize) -> Option<u64> {
    let slice = bytes.get(at..at.checked_add(n)?)?;
    Some(slice.iter().fold(0, |value, byte| (value << 8) | u64::from(*byte)))
}

/// The sign-and-magnitude integer of `bytes[at..at + n]` (GRIB2's signed form), if it is there.
pub fn signed(bytes: &[u8], at: usize, n: usize) -> Option<i64> {
    let value = unsigned(bytes, at, n)?;
    let sign = 1u64 << (8 * n - 1);
    let magnitude = i64::try_from(value & !sign).ok()?;
    Some(if value & sign != 0 { -magnitude } else { magnitude })
}

/// Walks the message at `start` (its `GRIB` magic), adds its fields, returns where it ends.
fn walk_message(
    bytes: &[u8],
    start: usize,
    message: usize,
    fields: &mut Vec<FieldSections>,
) -> Result<usize, ForecastError> {
    let at = |what: &str| format!("message {message} (byte {start}): {what}");
    let edition = *bytes.get(start + 7).ok_or_else(|| ForecastError::Truncated(at("section 0 is cut short")))?;
    match edition {
        2 => {}
        1 => {
            return Err(ForecastError::NotGrib(at(
                "this is GRIB edition 1, which the server does not read: send GRIB2 (NCEP publishes its models in GRIB2)",
            )));
        }
        other => return Err(ForecastError::NotGrib(at(&format!("GRIB edition {other} is not GRIB2")))),
    }
    let discipline = bytes[start + 6];
    let declared =
        unsigned(bytes, start + 8, 8).ok_or_else(|| ForecastError::Truncated(at("section 0 is cut short")))?;
    let available = (bytes.len() - start) as u64;
    if declared > available {
        return Err(ForecastError::Truncated(at(&format!(
            "the message declares {declared} bytes and the body has {available} from its start"
        ))));
    }
    if declared < 16 + 4 {
        return Err(ForecastError::Malformed(at(&format!("a message of {declared} bytes is too short"))));
    }
    let end = start + declared as usize;
    let (mut identification, mut grid, mut product, mut representation, mut bitmap) = (None, None, None, None, None);
    let mut points = None;
    let mut position = start + 16;
    loop {
        if bytes.get(position..position + 4) == Some(b"7777") {
            if position + 4 != end {
                return Err(ForecastError::Malformed(at("its end marker 7777 is not where its length says it ends")));
            }
            return Ok(end);
        }
        let length = unsigned(&bytes[..end], position, 4)
            .ok_or_else(|| ForecastError::Truncated(at("a section runs past the message's end")))?
            as usize;
        let number = *bytes[..end]
            .get(position + 4)
            .ok_or_else(|| ForecastError::Truncated(at("a section runs past the message's end")))?;
        if length < 5 || position.saturating_add(length) > end - 4 {
            return Err(ForecastError::Malformed(at(&format!(
                "section {number} at byte {position} declares {length} bytes, which the message does not hold"
            ))));
        }
        let range = position..position + length;
        match number {
            1 => identification = Some(range),
            2 => {}
            3 => {
                let declared_points = unsigned(bytes, position + 6, 4).unwrap_or(0) as usize;
                if declared_points == 0 || declared_points > MAX_POINTS {
                    return Err(ForecastError::TooLarge(at(&format!(
                        "its grid declares {declared_points} points; the server reads grids of 1 to {MAX_POINTS} points"
                    ))));
                }
                points = Some(declared_points);
                grid = Some(range);
            }
            4 => product = Some(range),
            5 => representation = Some(range),
            6 => {
                // 254: the bitmap defined earlier in this message applies.
                if length < 6 {
                    return Err(ForecastError::Malformed(at("a bitmap section has no indicator")));
                }
                if bytes[position + 5] != 254 {
                    bitmap = Some(range);
                } else if bitmap.is_none() {
                    return Err(ForecastError::Malformed(at(
                        "a field refers to an earlier bitmap (indicator 254) and the message has none",
                    )));
                }
            }
            7 => {
                let missing =
                    |what: &str| ForecastError::Malformed(at(&format!("a data section comes before its {what}")));
                fields.push(FieldSections {
                    message,
                    discipline,
                    identification: identification.clone().ok_or_else(|| missing("section 1"))?,
                    grid: grid.clone().ok_or_else(|| missing("section 3"))?,
                    product: product.clone().ok_or_else(|| missing("section 4"))?,
                    representation: representation.clone().ok_or_else(|| missing("section 5"))?,
                    bitmap: bitmap.clone().ok_or_else(|| missing("section 6"))?,
                    data: range,
                    points: points.unwrap_or(0),
                });
                if fields.len() > MAX_FIELDS {
                    return Err(ForecastError::TooLarge(format!("the file holds more than {MAX_FIELDS} fields")));
                }
            }
            other => {
                return Err(ForecastError::Malformed(at(&format!(
                    "section {other} at byte {position} is not a GRIB2 section"
                ))));
            }
        }
        position += length;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A message of `sections` (each given whole, its length included) with discipline 0.
    pub fn message(sections: &[Vec<u8>]) -> Vec<u8> {
        let body: Vec<u8> = sections.concat();
        let total = (16 + body.len() + 4) as u64;
        let mut bytes = b"GRIB\0\0\0\x02".to_vec();
        bytes.extend_from_slice(&total.to_be_bytes());
        bytes.extend_from_slice(&body);
        bytes.extend_from_slice(b"7777");
        bytes
    }

    /// A section of `number` with `payload` after its five bytes of header.
    pub fn section(number: u8, payload: &[u8]) -> Vec<u8> {
        let mut bytes = ((5 + payload.len()) as u32).to_be_bytes().to_vec();
        bytes.push(number);
        bytes.extend_from_slice(payload);
        bytes
    }

    #[test]
    fn integers_are_big_endian_and_signed_ones_sign_and_magnitude() {
        assert_eq!(unsigned(&[1, 2], 0, 2), Some(258));
        assert_eq!(signed(&[0x80, 0x05], 0, 2), Some(-5));
        assert_eq!(signed(&[0x00, 0x05], 0, 2), Some(5));
        assert_eq!(unsigned(&[1], 0, 2), None);
    }

    #[test]
    fn edition_1_and_other_bodies_are_told_apart() {
        assert!(matches!(fields(b"hello"), Err(ForecastError::NotGrib(_))));
        let grib1 = b"GRIB\x00\x00\x20\x01rest of it";
        let Err(ForecastError::NotGrib(detail)) = fields(grib1) else { panic!() };
        assert!(detail.contains("edition 1"), "{detail}");
    }

    #[test]
    fn a_message_longer_than_the_body_is_truncated() {
        let mut bytes = message(&[section(1, &[0; 16])]);
        bytes.truncate(bytes.len() - 3);
        assert!(matches!(fields(&bytes), Err(ForecastError::Truncated(_))));
    }

    #[test]
    fn a_huge_grid_declared_in_a_few_bytes_is_refused_before_anything_is_read() {
        // Section 3 declaring 4,294,967,295 points in 14 bytes.
        let grid = section(3, &[0, 0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0]);
        let bytes = message(&[section(1, &[0; 16]), grid]);
        assert!(bytes.len() < 60);
        let Err(ForecastError::TooLarge(detail)) = fields(&bytes) else { panic!() };
        assert!(detail.contains("4294967295 points"), "{detail}");
    }

    #[test]
    fn a_section_longer_than_its_message_is_refused() {
        let mut bytes = message(&[section(1, &[0; 16])]);
        // Section 1's length made 1,000,000.
        bytes[16..20].copy_from_slice(&1_000_000u32.to_be_bytes());
        assert!(matches!(fields(&bytes), Err(ForecastError::Malformed(_))));
    }

    #[test]
    fn a_file_without_fields_is_refused() {
        let bytes = message(&[section(1, &[0; 16])]);
        assert!(matches!(fields(&bytes), Err(ForecastError::Malformed(detail)) if detail.contains("no field")));
    }
}
