//! Splitting Fortran-style numeric text into numbers, including fields that touch.

/// Split `line` into numbers: whitespace separates, and inside a chunk a new number
/// starts wherever the previous one is complete, so `1.23E+00-4.56E-01` gives two
/// values. Exponent markers `E`, `e`, `D`, `d` are accepted. Returns the parsed values
/// with their text, or the offending chunk.
pub fn scan_numbers(line: &str) -> Result<Vec<(f64, &str)>, String> {
    let mut out = Vec::new();
    for chunk in line.split_whitespace() {
        let mut rest = chunk;
        while !rest.is_empty() {
            let len = number_prefix_len(rest.as_bytes());
            if len == 0 {
                return Err(format!("`{chunk}` is not a number"));
            }
            let text = &rest[..len];
            let v: f64 = text
                .replace(['D', 'd'], "E")
                .parse()
                .map_err(|_| format!("`{chunk}` is not a number"))?;
            out.push((v, text));
            rest = &rest[len..];
        }
    }
    Ok(out)
}

/// Length of the longest prefix of `b` of the form `[+-]?digits[.digits]([EeDd][+-]?digits)?`.
fn number_prefix_len(b: &[u8]) -> usize {
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let d0 = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut nd = i - d0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let f0 = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        nd += i - f0;
    }
    if nd == 0 {
        return 0;
    }
    if i < b.len() && matches!(b[i], b'E' | b'e' | b'D' | b'd') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let e0 = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > e0 {
            i = j;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_fields() {
        let v: Vec<f64> = scan_numbers(" 1.23E+00-4.56E-01  7.0e-3 2 -1.5D+02")
            .unwrap()
            .into_iter()
            .map(|x| x.0)
            .collect();
        assert_eq!(v, vec![1.23, -0.456, 0.007, 2.0, -150.0]);
        assert!(scan_numbers("1.0 abc").is_err());
        assert_eq!(scan_numbers("0.00000E+000").unwrap().len(), 1);
    }
}
