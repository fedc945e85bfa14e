//! The command line's syntax for sweep axes (`0.1,0.2` or `START:STOP:N`) and shards
//! (`K/N`), read into the typed values of `hpea-sweep`.

use hpea_sweep::{check_distinct, check_grid_size, f64_key, Shard, SweepError};

fn invalid(field: &str, value: &str, allowed: &str) -> SweepError {
    SweepError::InvalidParameter(hpea_fmt::InvalidParameter {
        field: field.into(),
        value: value.into(),
        allowed: allowed.into(),
    })
}

/// Parses `K/N` (1 <= K <= N): [`Shard::parse`].
pub fn parse_shard(text: &str) -> Result<Shard, SweepError> {
    Shard::parse("--shard", text)
}

/// The number of values of an axis as [`parse_axis`] reads it, without expanding it: check
/// the grid's size ([`check_grid_size`]) with these before parsing the axes.
pub fn axis_len(name: &str, text: &str) -> Result<u64, SweepError> {
    let parts: Vec<&str> = text.split(':').collect();
    match parts.len() {
        3 => match parts[2].trim().parse::<u64>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(invalid(name, text, "START:STOP:N with a whole N >= 1")),
        },
        1 => Ok(text.split(',').count() as u64),
        _ => Err(invalid(
            name,
            text,
            "a comma-separated list of numbers or START:STOP:N",
        )),
    }
}

/// Parses an axis: a comma list `0.1,0.2` or a range `START:STOP:N` (N evenly spaced values
/// including both ends). A value listed twice is an error ([`check_distinct`]), and so is an
/// axis longer than [`hpea_sweep::MAX_POINTS`].
pub fn parse_axis(name: &str, text: &str) -> Result<Vec<f64>, SweepError> {
    let bad = |why: &str| invalid(name, text, why);
    check_grid_size(&[(name, axis_len(name, text)?)])?;
    let parts: Vec<&str> = text.split(':').collect();
    let values = if parts.len() == 3 {
        let start: f64 = parts[0]
            .trim()
            .parse()
            .map_err(|_| bad("START:STOP:N with numbers"))?;
        let stop: f64 = parts[1]
            .trim()
            .parse()
            .map_err(|_| bad("START:STOP:N with numbers"))?;
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad("START:STOP:N with a whole N >= 1"))?;
        if n == 1 {
            vec![start]
        } else {
            (0..n)
                .map(|i| start + (stop - start) * i as f64 / (n - 1) as f64)
                .collect()
        }
    } else if parts.len() == 1 {
        text.split(',')
            .map(|t| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|_| bad("a comma-separated list of numbers or START:STOP:N"))
            })
            .collect::<Result<Vec<_>, _>>()?
    } else {
        return Err(bad("a comma-separated list of numbers or START:STOP:N"));
    };
    if values.iter().any(|v| !v.is_finite()) {
        return Err(bad("finite numbers"));
    }
    check_distinct(name, &values, f64_key)?;
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert!(parse_shard("0/3").is_err());
        assert!(parse_shard("4/3").is_err());
        assert!(parse_shard("x").is_err());
        assert_eq!(parse_shard("2/5").unwrap(), Shard { k: 2, n: 5 });
    }

    #[test]
    fn axes_parse_lists_and_ranges() {
        assert_eq!(parse_axis("s", "0.1,0.2").unwrap(), vec![0.1, 0.2]);
        assert_eq!(parse_axis("s", "0:1:3").unwrap(), vec![0.0, 0.5, 1.0]);
        assert!(parse_axis("s", "0:1:0").is_err());
        assert!(parse_axis("s", "a,b").is_err());
        assert!(parse_axis("s", "NaN").is_err());
        assert!(parse_axis("s", "0.1,0.2,0.1").is_err());
        assert!(parse_axis("s", "0.1:0.1:2").is_err());
    }

    #[test]
    fn a_range_axis_is_counted_not_expanded() {
        assert_eq!(axis_len("s", "0:1:100000000000").unwrap(), 100_000_000_000);
        assert!(parse_axis("s", "0:1:100000000000")
            .unwrap_err()
            .to_string()
            .contains("at most 1000000000 points"));
    }
}
