//! Times of a forecast: UTC instants as seconds since 1970, read from section 1 and from RFC 3339
//! text, written as RFC 3339 (`2011-01-15T12:00:00Z`).

/// Seconds since 1970-01-01T00:00:00Z.
pub type Seconds = i64;

/// Days since 1970-01-01 of a proleptic Gregorian date (Hinnant's `days_from_civil`).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let year = if month <= 2 { year - 1 } else { year };
    let era = year.div_euclid(400);
    let year_of_era = year - era * 400;
    let day_of_year = (153 * (month + if month > 2 { -3 } else { 9 }) + 2) / 5 + day - 1;
    let day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
    era * 146_097 + day_of_era - 719_468
}

/// The date of `days` since 1970-01-01: year, month, day.
fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z - era * 146_097;
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let mp = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    (year_of_era + era * 400 + i64::from(month <= 2), month, day)
}

/// The instant of a UTC date and time, if the fields are a real date and time.
pub fn instant(year: i64, month: i64, day: i64, hour: i64, minute: i64, second: i64) -> Option<Seconds> {
    let days_in_month = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        2 => 28,
        _ => return None,
    };
    let valid = (1..=days_in_month).contains(&day)
        && (0..24).contains(&hour)
        && (0..60).contains(&minute)
        && (0..60).contains(&second);
    valid.then(|| days_from_civil(year, month, day) * 86_400 + hour * 3600 + minute * 60 + second)
}

/// `seconds` as RFC 3339 in UTC, to the second.
pub fn format(seconds: Seconds) -> String {
    let (days, rest) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    let (year, month, day) = civil_from_days(days);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rest / 3600, rest / 60 % 60, rest % 60)
}

/// The instant of RFC 3339 text (`2011-01-15T12:00:00Z`, `2011-01-15T07:00:00-05:00`; a `t`,
/// `z` or space as RFC 3339 allows; a fraction of a second), or `None` if it is not one.
pub fn parse(text: &str) -> Option<(Seconds, f64)> {
    let bytes = text.as_bytes();
    let digits = |range: std::ops::Range<usize>| -> Option<i64> {
        let part = text.get(range)?;
        part.bytes().all(|b| b.is_ascii_digit()).then(|| part.parse().ok())?
    };
    if bytes.len() < 20 || bytes[4] != b'-' || bytes[7] != b'-' || !matches!(bytes[10], b'T' | b't' | b' ') {
        return None;
    }
    if bytes[13] != b':' || bytes[16] != b':' {
        return None;
    }
    let (year, month, day) = (digits(0..4)?, digits(5..7)?, digits(8..10)?);
    let (hour, minute, second) = (digits(11..13)?, digits(14..16)?, digits(17..19)?);
    let mut rest = &text[19..];
    let mut fraction = 0.0;
    if let Some(after) = rest.strip_prefix('.') {
        let end = after.find(|c: char| !c.is_ascii_digit()).unwrap_or(after.len());
        if end == 0 {
            return None;
        }
        fraction = format!("0.{}", &after[..end]).parse().ok()?;
        rest = &after[end..];
    }
    let offset = match rest {
        "Z" | "z" => 0,
        _ => {
            let sign = match rest.as_bytes().first()? {
                b'+' => 1,
                b'-' => -1,
                _ => return None,
            };
            if rest.len() != 6 || rest.as_bytes()[3] != b':' {
                return None;
            }
            let (hours, minutes) = (digits_of(&rest[1..3])?, digits_of(&rest[4..6])?);
            if hours > 23 || minutes > 59 {
                return None;
            }
            sign * (hours * 3600 + minutes * 60)
        }
    };
    Some((instant(year, month, day, hour, minute, second)? - offset, fraction))
}

/// The number of a run of ASCII digits.
fn digits_of(text: &str) -> Option<i64> {
    text.bytes().all(|b| b.is_ascii_digit()).then(|| text.parse().ok())?
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instants_round_trip_through_rfc_3339() {
        let noon = instant(2011, 1, 15, 12, 0, 0).unwrap();
        assert_eq!(noon, 1_295_092_800);
        assert_eq!(format(noon), "2011-01-15T12:00:00Z");
        assert_eq!(parse("2011-01-15T12:00:00Z"), Some((noon, 0.0)));
        assert_eq!(parse("2011-01-15T07:00:00-05:00"), Some((noon, 0.0)));
        assert_eq!(parse("2011-01-15t12:00:00.250z"), Some((noon, 0.25)));
        assert_eq!(format(instant(2000, 2, 29, 23, 59, 59).unwrap()), "2000-02-29T23:59:59Z");
        assert_eq!(format(instant(1969, 12, 31, 0, 0, 0).unwrap()), "1969-12-31T00:00:00Z");
    }

    #[test]
    fn what_is_not_rfc_3339_is_refused() {
        for text in [
            "2011-01-15",
            "2011-01-15T12:00:00",
            "2011-02-30T12:00:00Z",
            "2011-01-15T24:00:00Z",
            "2011-01-15T12:00:00+5:00",
            "2011-01-15T12:00:00.Z",
            "20x1-01-15T12:00:00Z",
            "2011-01-15T12:00:00Zjunk",
        ] {
            assert_eq!(parse(text), None, "{text}");
        }
    }
}
