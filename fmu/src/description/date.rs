//! The generation time: `SOURCE_DATE_EPOCH` (reproducible builds) or now, in UTC.

use std::time::{SystemTime, UNIX_EPOCH};

/// A UTC calendar date and time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Civil {
    pub year: i64,
    pub month: u32,
    pub day: u32,
    pub hour: u32,
    pub minute: u32,
    pub second: u32,
}

impl Civil {
    /// The date and time of `secs` seconds after 1970-01-01T00:00:00Z (proleptic Gregorian).
    pub fn from_unix(secs: i64) -> Civil {
        let days = secs.div_euclid(86_400);
        let rem = secs.rem_euclid(86_400);
        // Days to civil date, counting in 400-year eras that start on March 1st (so the leap
        // day is the last day of an era-year).
        let z = days + 719_468;
        let era = z.div_euclid(146_097);
        let doe = z.rem_euclid(146_097); // day of era, [0, 146096]
        let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // [0, 399]
        let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // day of year from March 1st
        let mp = (5 * doy + 2) / 153; // month from March, [0, 11]
        let day = doy - (153 * mp + 2) / 5 + 1;
        let month = if mp < 10 { mp + 3 } else { mp - 9 };
        let year = yoe + era * 400 + i64::from(month <= 2);
        Civil {
            year,
            month: month as u32,
            day: day as u32,
            hour: (rem / 3600) as u32,
            minute: (rem % 3600 / 60) as u32,
            second: (rem % 60) as u32,
        }
    }

    /// `YYYY-MM-DDThh:mm:ssZ` (`xs:dateTime` in UTC).
    pub fn iso8601(&self) -> String {
        format!(
            "{:04}-{:02}-{:02}T{:02}:{:02}:{:02}Z",
            self.year, self.month, self.day, self.hour, self.minute, self.second
        )
    }
}

/// Seconds since the Unix epoch of the generation: `SOURCE_DATE_EPOCH` if set, else now.
pub fn generation_time() -> Result<i64, String> {
    match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(s) if !s.trim().is_empty() => parse_epoch(&s),
        _ => SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_err(|e| format!("the system clock is before 1970: {e}"))
            .and_then(|d| i64::try_from(d.as_secs()).map_err(|e| e.to_string())),
    }
}

fn parse_epoch(s: &str) -> Result<i64, String> {
    match s.trim().parse::<i64>() {
        Ok(secs) if (0..=253_402_300_799).contains(&secs) => Ok(secs),
        _ => Err(format!(
            "SOURCE_DATE_EPOCH must be a number of seconds between 0 and 253402300799 \
             (year 9999), got {s:?}"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent reference: walk the calendar day by day.
    fn naive(secs: i64) -> Civil {
        let leap = |y: i64| (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
        let month_len = |y: i64, m: u32| match m {
            2 if leap(y) => 29,
            2 => 28,
            4 | 6 | 9 | 11 => 30,
            _ => 31,
        };
        let mut days = secs / 86_400;
        let (mut y, mut m) = (1970, 1);
        loop {
            let year_len = if leap(y) { 366 } else { 365 };
            if days < year_len {
                break;
            }
            days -= year_len;
            y += 1;
        }
        while days >= month_len(y, m) {
            days -= month_len(y, m);
            m += 1;
        }
        let rem = secs % 86_400;
        Civil {
            year: y,
            month: m,
            day: days as u32 + 1,
            hour: (rem / 3600) as u32,
            minute: (rem % 3600 / 60) as u32,
            second: (rem % 60) as u32,
        }
    }

    #[test]
    fn matches_day_by_day_calendar() {
        // About weekly over 200 years, at varying times of day (2000 is a leap year, 2100 not).
        let mut s = 0i64;
        while s < 200 * 365 * 86_400 {
            assert_eq!(Civil::from_unix(s), naive(s), "{s}");
            s += 7 * 86_400 + 3_637;
        }
    }

    #[test]
    fn formats_utc() {
        assert_eq!(Civil::from_unix(0).iso8601(), "1970-01-01T00:00:00Z");
        // 2000-02-29T12:34:56Z, computed by hand: 11016 days + 45296 s
        assert_eq!(
            Civil::from_unix(11_016 * 86_400 + 45_296).iso8601(),
            "2000-02-29T12:34:56Z"
        );
    }

    #[test]
    fn epoch_parsing() {
        assert_eq!(parse_epoch("1700000000"), Ok(1_700_000_000));
        assert_eq!(parse_epoch(" 42\n"), Ok(42));
        assert!(parse_epoch("-1").is_err());
        assert!(parse_epoch("soon").is_err());
    }
}
