//! Numbers of the text and binary formats: finite or refused, with a message for the error.

/// Parses a number of a text format, refusing NaN and infinities.
pub(crate) fn parse_finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("`{s}` is not finite ({v})")),
        Err(_) if s.trim().is_empty() => Err("empty field where a number is expected".into()),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// Validates a value read from a binary file.
pub(crate) fn check_finite(v: f64, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} is not finite ({v})"))
    }
}
